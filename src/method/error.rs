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

/// `method`'s free-motion calibration for `robot` in `table` (`robot_of` names each entry's
/// robot); without one, an error naming the robots it has and what to run to calibrate
/// another (`examples/<example>.rs`).
pub(crate) fn calibration_for<'t, T>(
    table: &'t [T],
    robot_of: impl Fn(&T) -> &str,
    method: &str,
    robot: &str,
    example: &str,
) -> Result<&'t T, MethodError> {
    table
        .iter()
        .find(|entry| robot_of(entry) == robot)
        .ok_or_else(|| MethodError::Invalid {
            method: method.into(),
            message: format!(
                "no free-motion calibration for robot {robot:?} (calibrated: {}); run \
                 examples/{example}.rs",
                table.iter().map(&robot_of).collect::<Vec<_>>().join(", ")
            ),
        })
}
