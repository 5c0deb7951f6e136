//! The 2021 report's Table 5.1, for reproduction (`upright reproduce report-2021`).
//!
//! Gurram, Gebel & Poojary (2021), "Model of a standing bus passenger", Chalmers
//! TME180 project report 2021:03, Table 5.1: L = 0.98 m, M = 77.8 kg.

/// One row of Table 5.1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportCase {
    /// The scenario preset that runs this case with the report's model.
    pub scenario: &'static str,
    /// Acceleration profile as the report names it.
    pub profile: &'static str,
    /// Facing direction as the report names it.
    pub facing: &'static str,
    /// The report's model prediction \[s\].
    pub report_model_s: f64,
    /// The volunteer test result \[s\].
    pub volunteer_s: f64,
}

/// Table 5.1 of the report.
pub const TABLE_5_1: [ReportCase; 4] = [
    ReportCase {
        scenario: "report-2021-low-front",
        profile: "low",
        facing: "front",
        report_model_s: 3.33,
        volunteer_s: 3.36,
    },
    ReportCase {
        scenario: "report-2021-low-back",
        profile: "low",
        facing: "back",
        report_model_s: 3.19,
        volunteer_s: 3.21,
    },
    ReportCase {
        scenario: "report-2021-high-front",
        profile: "high",
        facing: "front",
        report_model_s: 0.390,
        volunteer_s: 0.420,
    },
    ReportCase {
        scenario: "report-2021-high-back",
        profile: "high",
        facing: "back",
        report_model_s: 0.430,
        volunteer_s: 0.520,
    },
];
