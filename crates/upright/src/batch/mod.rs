//! Many cases at once: grids of scenario keys (sweeps), drawn populations, the
//! tolerance envelope of braking pulses, the lean-release search and the
//! calibration fit. Cases run on the rayon pool in chunks; each case is independent
//! and reproducible from its index.

pub(crate) mod calibration;
pub(crate) mod columns;
pub(crate) mod envelope;
pub(crate) mod lanes;
pub(crate) mod population;
pub(crate) mod release;
pub(crate) mod rows;
pub(crate) mod scan;
pub(crate) mod sweep;

pub use calibration::{
    cross_validate, fit, predict, CalibrationError, Case, Dataset, Fit, FreeKey, Observable,
    Prediction, Role, Score, OUTCOME_MARGIN_SD,
};
pub use columns::{
    outcome_header, INVALID_OUTCOME, OUTCOME_COLUMNS, PEAK_COLUMNS, PERSON_COLUMNS,
    PERSON_NUMBER_COLUMNS,
};
pub use envelope::{
    bisect, bisect_with, check, envelope, envelope_with, facings, pulse_scenario, EnvelopePoint,
    EnvelopeSpec, Motion, Subjects, PEAK_TOLERANCE_MPS2,
};
pub use lanes::{run_chunked_cases, Engine, BLOCK_CASES};
pub use population::{
    case_rng, wilson, Dist, FacingDraw, Group, GroupSummary, Person, Population, Summary,
    QUANTILES, QUANTILE_BIN_S, Z_95,
};
pub use release::{
    lean_release, recovers, static_lean_limit_rad, ReleaseError, ReleaseReport,
    TORQUE_ONSET_THRESHOLD_NM,
};
pub use rows::{run_rows, RowBlock};
pub use scan::{
    evaluate_events, event_scenario, Cut, Event, EventKind, EventOutcome, EventSubjects, Exposure,
    PassengerOutcome, RankLine, Ranking, ScanSettings, ScanStats, Scanner, MAX_GAP_DEFAULT_S,
    REACTION_WINDOW_S, THRESHOLD_DEFAULT_MPS2,
};
pub use sweep::{
    expand_profile_preset, grid_value, parse_range, run_case, run_case_with, run_chunked,
    run_chunked_in, Axis, CaseError, CaseResult, Sweep, CASE_OPTIONS, CHUNKS_AHEAD, CHUNK_CASES,
    LARGE_SWEEP_CASES,
};
