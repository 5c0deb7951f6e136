//! Controllers, criteria, profiles and outputs do what their documentation says.
