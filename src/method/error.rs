//! Why a method cannot be named or configured.

/// Why a method configuration (`NAME[:key=value,…]`) cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MethodError {
    #[error("method {text:?}: expected NAME or NAME:key=value,key=value")]
    Syntax { text: String },
    #[error("no method named {name:?} (methods: {known}; see `axode methods`)")]
    UnknownMethod { name: String, known: String },
    #[error("method {method}: no parameter {key:?} (parameters: {known})")]
    UnknownParam {
        method: String,
        key: String,
        known: String,
    },
    #[error("method {method}: parameter {key} given twice")]
    DuplicateParam { method: String, key: String },
    #[error("method {method}: {key}={value:?}: expected {expected}")]
    BadValue {
        method: String,
        key: String,
        value: String,
        expected: String,
    },
    /// Values that parse but do not fit the robot or each other.
    #[error("method {method}: {message}")]
    Invalid { method: String, message: String },
}

impl MethodError {
    /// `method` has free-motion scales for the robots in `calibrated` only, and `robot` is not
    /// one of them: what to run to calibrate it (`examples/<example>.rs`).
    pub(crate) fn uncalibrated<'a>(
        method: &str,
        robot: &str,
        calibrated: impl Iterator<Item = &'a str>,
        example: &str,
    ) -> Self {
        MethodError::Invalid {
            method: method.into(),
            message: format!(
                "no free-motion calibration for robot {robot:?} (calibrated: {}); run \
                 examples/{example}.rs",
                calibrated.collect::<Vec<_>>().join(", ")
            ),
        }
    }
}
