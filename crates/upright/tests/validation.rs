//! Bad input is refused with the field, the value and the fix.
