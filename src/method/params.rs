//! A method's typed parameters: what it declares ([`ParamSpec`]), and the values a
//! configuration gives them ([`Params`]), parsed from `key=value` text.

use super::MethodError;

/// What values a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamKind {
    /// A finite number in a range.
    Float(Bound),
    /// A finite number per segment: one value for every segment (`8`) or one per segment
    /// separated by `/` (`8/10/10`).
    FloatPerSegment(Bound),
    /// A whole number in `min..=max`.
    Int {
        min: u64,
        max: u64,
    },
    Bool,
    /// One of the listed words.
    Choice(&'static [&'static str]),
}

/// The longest span of time a method's window, delay or hold may take, s. A minute is far past
/// every window a detector would use (they are tenths of a second) and short enough that a
/// window's samples stay few (4 800 at 80 Hz).
pub const MAX_SPAN_S: f64 = 60.0;

/// The range a number must lie in: finite, at least (or above) `min`, at most `max`.
///
/// Every number a method takes has an upper bound as well as a lower one: a value no experiment
/// would use (a window of 1e308 s, a prior of 1e-9 °) is refused with the range it must lie in,
/// rather than run for minutes or allocate without end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    min: f64,
    min_open: bool,
    max: f64,
}

impl Bound {
    /// `min ≤ x ≤ max`.
    pub const fn within(min: f64, max: f64) -> Self {
        Self {
            min,
            min_open: false,
            max,
        }
    }

    /// `min < x ≤ max`.
    pub const fn above(min: f64, max: f64) -> Self {
        Self {
            min,
            min_open: true,
            max,
        }
    }

    pub fn admits(self, x: f64) -> bool {
        x.is_finite()
            && x <= self.max
            && if self.min_open {
                x > self.min
            } else {
                x >= self.min
            }
    }

    /// The range, for people (`a number > 0 and ≤ 60`).
    pub fn describe(self) -> String {
        let op = if self.min_open { ">" } else { "≥" };
        format!(
            "a number {op} {} and ≤ {}",
            crate::text_pos::shown(self.min),
            crate::text_pos::shown(self.max)
        )
    }
}

/// One parameter a method declares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// The key, with its unit where it has one (`epsilon_mm`).
    pub name: &'static str,
    pub kind: ParamKind,
    /// What it is when not given, for people (`axode methods`): a value, or where it comes from
    /// ("the robot file's ε_k").
    pub default: &'static str,
    pub help: &'static str,
}

impl ParamSpec {
    /// What values it takes, for people.
    pub fn describe_kind(&self) -> String {
        match self.kind {
            ParamKind::Float(b) => b.describe(),
            ParamKind::FloatPerSegment(b) => {
                format!(
                    "{} (one for all segments, or one per segment: a/b/c)",
                    b.describe()
                )
            }
            ParamKind::Int { min, max } => format!("a whole number {min}..={max}"),
            ParamKind::Bool => "true or false".to_string(),
            ParamKind::Choice(words) => words.join(" | "),
        }
    }

    fn parse(&self, method: &str, text: &str) -> Result<ParamValue, MethodError> {
        let bad = || MethodError::BadValue {
            method: method.to_string(),
            key: self.name.to_string(),
            value: text.to_string(),
            expected: self.describe_kind(),
        };
        let number = |s: &str, b: Bound| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|&x| b.admits(x))
                .ok_or_else(bad)
        };
        Ok(match self.kind {
            ParamKind::Float(b) => ParamValue::Float(number(text, b)?),
            ParamKind::FloatPerSegment(b) => ParamValue::FloatList(
                text.split('/')
                    .map(|s| number(s, b))
                    .collect::<Result<_, _>>()?,
            ),
            ParamKind::Int { min, max } => ParamValue::Int(
                text.trim()
                    .parse::<u64>()
                    .ok()
                    .filter(|n| (min..=max).contains(n))
                    .ok_or_else(bad)?,
            ),
            ParamKind::Bool => ParamValue::Bool(text.trim().parse().map_err(|_| bad())?),
            ParamKind::Choice(words) => ParamValue::Choice(
                words
                    .iter()
                    .find(|w| w.eq_ignore_ascii_case(text.trim()))
                    .ok_or_else(bad)?,
            ),
        })
    }
}

/// A parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Float(f64),
    FloatList(Vec<f64>),
    Int(u64),
    Bool(bool),
    Choice(&'static str),
}

impl std::fmt::Display for ParamValue {
    /// The canonical text: numbers in shortest round-trip form, lists joined by `/`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Float(x) => write!(f, "{x}"),
            ParamValue::FloatList(v) => {
                let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                write!(f, "{}", parts.join("/"))
            }
            ParamValue::Int(n) => write!(f, "{n}"),
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Choice(w) => write!(f, "{w}"),
        }
    }
}

impl ParamValue {
    fn to_json(&self) -> serde_json::Value {
        match self {
            ParamValue::Float(x) => serde_json::json!(x),
            ParamValue::FloatList(v) => serde_json::json!(v),
            ParamValue::Int(n) => serde_json::json!(n),
            ParamValue::Bool(b) => serde_json::json!(b),
            ParamValue::Choice(w) => serde_json::json!(w),
        }
    }
}

/// The parameters a configuration gives, in the method's declared order; a parameter not given
/// takes the method's default.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Params {
    values: Vec<(&'static str, ParamValue)>,
}

impl Params {
    /// Parses `key=value` assignments for `method`, whose parameters are `specs`.
    ///
    /// # Errors
    /// An unknown key, a key given twice, or a value the parameter does not take.
    pub fn parse(
        method: &str,
        specs: &'static [ParamSpec],
        assignments: &[(String, String)],
    ) -> Result<Self, MethodError> {
        let mut given: Vec<(usize, ParamValue)> = Vec::with_capacity(assignments.len());
        for (key, text) in assignments {
            let i = specs
                .iter()
                .position(|s| s.name == key.trim())
                .ok_or_else(|| MethodError::UnknownParam {
                    method: method.to_string(),
                    key: key.clone(),
                    known: specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
                })?;
            if given.iter().any(|(j, _)| *j == i) {
                return Err(MethodError::DuplicateParam {
                    method: method.to_string(),
                    key: key.clone(),
                });
            }
            given.push((i, specs[i].parse(method, text)?));
        }
        given.sort_by_key(|(i, _)| *i);
        Ok(Self {
            values: given.into_iter().map(|(i, v)| (specs[i].name, v)).collect(),
        })
    }

    /// `key=value,key=value` in declared order (empty without parameters): the configuration's
    /// canonical text, the same for every way of writing it.
    pub fn text(&self) -> String {
        self.values
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The given values as a JSON object (keys in declared order are sorted by serde_json).
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.values
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_json()))
            .collect()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    pub fn get(&self, key: &str) -> Option<&ParamValue> {
        self.values.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }

    /// A `Float` parameter's value, if given.
    pub fn f64(&self, key: &str) -> Option<f64> {
        match self.get(key)? {
            ParamValue::Float(x) => Some(*x),
            _ => None,
        }
    }

    /// A `FloatPerSegment` parameter's values, if given.
    pub fn f64_list(&self, key: &str) -> Option<&[f64]> {
        match self.get(key)? {
            ParamValue::FloatList(v) => Some(v),
            _ => None,
        }
    }

    /// A `FloatPerSegment` parameter's values for a robot of `n_segments`, if given: one value
    /// stands for every segment, a list is as given (its count is the caller's to check).
    pub fn f64_per_segment(&self, key: &str, n_segments: usize) -> Option<Vec<f64>> {
        Some(match self.f64_list(key)? {
            [one] => vec![*one; n_segments],
            many => many.to_vec(),
        })
    }

    pub fn u64(&self, key: &str) -> Option<u64> {
        match self.get(key)? {
            ParamValue::Int(n) => Some(*n),
            _ => None,
        }
    }

    pub fn bool(&self, key: &str) -> Option<bool> {
        match self.get(key)? {
            ParamValue::Bool(b) => Some(*b),
            _ => None,
        }
    }

    pub fn choice(&self, key: &str) -> Option<&'static str> {
        match self.get(key)? {
            ParamValue::Choice(w) => Some(w),
            _ => None,
        }
    }
}
