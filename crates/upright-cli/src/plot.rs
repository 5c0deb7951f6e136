//! Figures (filled in by the plotting work).
