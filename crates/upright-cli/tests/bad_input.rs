//! Every class of bad input, as a user meets it: exit status 2 and one clear message.
