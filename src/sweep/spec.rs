//! A sweep spec (docs/sweeps.md): the TOML file `axode sweep` runs.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Display;
use std::ops::Range;
use std::path::Path;

use toml::de::{DeArray, DeString, DeTable, DeValue};
use toml::Spanned;

use super::grid::{
    check_compliance, check_controller, check_fault, check_line_friction, check_line_friction_name,
    check_load_cells, check_number, check_positive_int, check_preset, ValueKind,
};
use super::{GridAxis, GridKey, GridValue, SweepError};
use crate::text_pos::line_column;

/// A Monte Carlo study as its file names it, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Scene names or paths, as written.
    pub scenes: Vec<String>,
    /// Seeds, in the order written (a range "1..30" is inclusive).
    pub seeds: Vec<u64>,
    /// Method configurations as the command line writes them (`paper:epsilon_mm=8`), parameter
    /// lists expanded.
    pub methods: Vec<String>,
    /// Where each of `methods` is written (one per configuration): its entry's field
    /// (`methods[2]`) and position, for the errors found when a configuration is resolved
    /// against the registry (an unknown method or parameter).
    pub method_origins: Vec<SpecPosition>,
    /// The grid's axes, in [`GridKey::ALL`] order.
    pub grid: Vec<GridAxis>,
}

/// Where a value is written in a spec file: its dotted field, 1-based line and column.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecPosition {
    pub field: String,
    pub line: usize,
    pub column: usize,
}

impl SweepSpec {
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates a spec from `text`; `path` names it in errors.
    ///
    /// # Errors
    /// [`SweepError::Parse`] for TOML syntax, a value of the wrong type, an unknown or a missing
    /// key; [`SweepError::Invalid`] for a value out of range, an empty list or a repeated
    /// scene, seed, method configuration or grid value. Both name the line and column of the
    /// value (of the key, for an unknown key) and its dotted field (`grid.hit_disk[2]`; indices
    /// are 1-based).
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, SweepError> {
        let cx = Cx { text, path };
        let root = DeTable::parse(text).map_err(|e| {
            let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            SweepError::Parse {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().trim_end().to_owned(),
            }
        })?;
        let (mut scenes, mut seeds, mut methods, mut grid) = (None, None, None, Vec::new());
        let mut method_origins = Vec::new();
        for (key, value) in in_file_order(root.get_ref()) {
            match key.get_ref().as_ref() {
                "scenes" => scenes = Some(cx.scenes(value)?),
                "seeds" => seeds = Some(cx.seeds(value)?),
                "methods" => {
                    let (configs, origins) = cx.methods(value)?;
                    methods = Some(configs);
                    method_origins = origins;
                }
                "grid" => grid = cx.grid(value)?,
                other => {
                    return Err(cx.parse_err(
                        key.span(),
                        other,
                        "unknown key; expected one of scenes, seeds, methods, grid",
                    ))
                }
            }
        }
        let missing = |field: &str, what: &str| {
            cx.parse_err(
                root.span().start..root.span().start,
                field,
                format!("is required ({what})"),
            )
        };
        Ok(SweepSpec {
            scenes: scenes.ok_or_else(|| missing("scenes", "the scene names or paths to run"))?,
            seeds: seeds
                .ok_or_else(|| missing("seeds", "a range \"1..30\" or an array of seeds"))?,
            methods: methods.ok_or_else(|| {
                missing(
                    "methods",
                    "the method configurations to evaluate, e.g. [\"paper\"]",
                )
            })?,
            method_origins,
            grid,
        })
    }

    /// The grid's keys, in column order.
    pub fn grid_keys(&self) -> Vec<GridKey> {
        self.grid.iter().map(|a| a.key).collect()
    }
}

/// At most this many seeds in a range (a typo such as `1..1000000000` is refused, not run).
const MAX_SEEDS: u64 = 1_000_000;

/// At most this many method configurations after expansion.
const MAX_METHOD_CONFIGS: usize = 10_000;

type Value<'i> = Spanned<DeValue<'i>>;
type Key<'i> = Spanned<DeString<'i>>;

/// The entries of a table in the order the file writes them (whatever the map's own order), so
/// that the first error reported is the first in the file.
fn in_file_order<'t, 'i>(table: &'t DeTable<'i>) -> Vec<(&'t Key<'i>, &'t Value<'i>)> {
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    entries
}

/// The type of a value with its article, for messages (`an integer`).
fn type_name(v: &DeValue<'_>) -> String {
    let t = v.type_str();
    let article = if matches!(t, "integer" | "array") {
        "an"
    } else {
        "a"
    };
    format!("{article} {t}")
}

/// Refuses a text that would break the string form `name:key=value,key=value`.
fn check_method_text(text: &str) -> Result<(), String> {
    if text.is_empty() {
        return Err("must not be empty".into());
    }
    match text.chars().find(|c| matches!(c, ',' | '=' | ':')) {
        Some(c) => Err(format!(
            "must not contain {c:?} (a configuration is written name:key=value,key=value), \
             got {text:?}"
        )),
        None => Ok(()),
    }
}

/// Builds the errors of one spec file.
struct Cx<'a> {
    text: &'a str,
    path: &'a Path,
}

impl Cx<'_> {
    /// [`SweepError::Parse`] at `span`: `field: message`.
    fn parse_err(&self, span: Range<usize>, field: &str, message: impl Display) -> SweepError {
        let (line, column) = line_column(self.text, span.start);
        SweepError::Parse {
            path: self.path.to_path_buf(),
            line,
            column,
            message: format!("{field}: {message}"),
        }
    }

    /// [`SweepError::Invalid`] at `span`.
    fn invalid(&self, span: Range<usize>, field: &str, message: impl Display) -> SweepError {
        let (line, column) = line_column(self.text, span.start);
        SweepError::Invalid {
            path: self.path.to_path_buf(),
            field: field.to_owned(),
            line,
            column,
            message: message.to_string(),
        }
    }

    fn wrong_type(&self, v: &Value<'_>, field: &str, expected: &str) -> SweepError {
        self.parse_err(
            v.span(),
            field,
            format!("expected {expected}, got {}", type_name(v.get_ref())),
        )
    }

    fn array<'v, 'i>(
        &self,
        v: &'v Value<'i>,
        field: &str,
        expected: &str,
    ) -> Result<&'v DeArray<'i>, SweepError> {
        match v.get_ref() {
            DeValue::Array(a) => Ok(a),
            _ => Err(self.wrong_type(v, field, expected)),
        }
    }

    fn string<'v>(
        &self,
        v: &'v Value<'_>,
        field: &str,
        expected: &str,
    ) -> Result<&'v str, SweepError> {
        match v.get_ref() {
            DeValue::String(s) => Ok(s),
            _ => Err(self.wrong_type(v, field, expected)),
        }
    }

    fn integer(&self, v: &Value<'_>, field: &str, expected: &str) -> Result<i64, SweepError> {
        match v.get_ref() {
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix()).map_err(|_| {
                self.parse_err(v.span(), field, format!("the integer {i} is out of range"))
            }),
            _ => Err(self.wrong_type(v, field, expected)),
        }
    }

    /// An integer or a float, as f64.
    fn number(&self, v: &Value<'_>, field: &str, expected: &str) -> Result<f64, SweepError> {
        match v.get_ref() {
            DeValue::Integer(_) => Ok(self.integer(v, field, expected)? as f64),
            DeValue::Float(x) => x.as_str().parse().map_err(|_| {
                self.parse_err(v.span(), field, format!("the float {x} is out of range"))
            }),
            _ => Err(self.wrong_type(v, field, expected)),
        }
    }

    /// `scenes = [..]`: names or paths, trimmed, at least one, none twice.
    fn scenes(&self, v: &Value<'_>) -> Result<Vec<String>, SweepError> {
        let list = self.array(v, "scenes", "an array of scene names or paths")?;
        if list.is_empty() {
            return Err(self.invalid(v.span(), "scenes", "needs at least one scene"));
        }
        let mut scenes: Vec<String> = Vec::with_capacity(list.len());
        for (i, x) in list.iter().enumerate() {
            let field = format!("scenes[{}]", i + 1);
            let scene = self.string(x, &field, "a scene name or path")?.trim();
            if scene.is_empty() {
                return Err(self.invalid(x.span(), &field, "must not be empty"));
            }
            if let Some(j) = scenes.iter().position(|s| s == scene) {
                return Err(self.invalid(
                    x.span(),
                    &field,
                    format!("{scene:?} repeats scenes[{}]", j + 1),
                ));
            }
            scenes.push(scene.to_owned());
        }
        Ok(scenes)
    }

    /// `seeds = "A..B"` (inclusive) or `seeds = [..]`.
    fn seeds(&self, v: &Value<'_>) -> Result<Vec<u64>, SweepError> {
        let list = match v.get_ref() {
            DeValue::String(s) => return self.seed_range(v.span(), s),
            DeValue::Array(a) => a,
            _ => {
                return Err(self.wrong_type(
                    v,
                    "seeds",
                    "a range \"A..B\" or an array of non-negative integers",
                ))
            }
        };
        if list.is_empty() {
            return Err(self.invalid(v.span(), "seeds", "needs at least one seed"));
        }
        let mut seeds: Vec<u64> = Vec::with_capacity(list.len());
        for (i, x) in list.iter().enumerate() {
            let field = format!("seeds[{}]", i + 1);
            let n = self.integer(x, &field, "a non-negative integer")?;
            let Ok(seed) = u64::try_from(n) else {
                return Err(self.invalid(
                    x.span(),
                    &field,
                    format!("must be a non-negative integer, got {n}"),
                ));
            };
            if let Some(j) = seeds.iter().position(|&s| s == seed) {
                return Err(self.invalid(
                    x.span(),
                    &field,
                    format!("seed {seed} repeats seeds[{}]", j + 1),
                ));
            }
            seeds.push(seed);
        }
        Ok(seeds)
    }

    fn seed_range(&self, span: Range<usize>, s: &str) -> Result<Vec<u64>, SweepError> {
        let bad = || {
            self.invalid(
                span.clone(),
                "seeds",
                format!(
                    "must be an inclusive range \"A..B\" of non-negative integers (\"1..30\"), \
                     got {s:?}"
                ),
            )
        };
        let number = |x: &str| {
            let x = x.trim();
            if x.is_empty() || !x.bytes().all(|b| b.is_ascii_digit()) {
                return None;
            }
            x.parse::<u64>().ok()
        };
        let (a, b) = s.trim().split_once("..").ok_or_else(bad)?;
        let (a, b) = (number(a).ok_or_else(bad)?, number(b).ok_or_else(bad)?);
        if a > b {
            return Err(self.invalid(
                span,
                "seeds",
                format!("the range {a}..{b} is empty: its first seed must not exceed its last"),
            ));
        }
        if b - a >= MAX_SEEDS {
            return Err(self.invalid(
                span,
                "seeds",
                format!("the range {a}..{b} holds more than {MAX_SEEDS} seeds"),
            ));
        }
        Ok((a..=b).collect())
    }

    /// `methods = [..]`: strings kept as written (trimmed), tables expanded; no configuration
    /// twice.
    fn methods(&self, v: &Value<'_>) -> Result<(Vec<String>, Vec<SpecPosition>), SweepError> {
        let list = self.array(
            v,
            "methods",
            "an array of method configurations (strings or tables)",
        )?;
        if list.is_empty() {
            return Err(self.invalid(
                v.span(),
                "methods",
                "needs at least one method configuration",
            ));
        }
        let mut methods: Vec<String> = Vec::new();
        let mut origins: Vec<SpecPosition> = Vec::new();
        // Each configuration → the 1-based entry that gave it first.
        let mut from: HashMap<String, usize> = HashMap::new();
        for (i, entry) in list.iter().enumerate() {
            let field = format!("methods[{}]", i + 1);
            let configs = match entry.get_ref() {
                DeValue::String(s) => {
                    let s = s.trim();
                    if s.is_empty() {
                        return Err(self.invalid(entry.span(), &field, "must not be empty"));
                    }
                    vec![s.to_owned()]
                }
                DeValue::Table(t) => self.method_table(entry.span(), t, &field, methods.len())?,
                _ => {
                    return Err(self.wrong_type(
                        entry,
                        &field,
                        "a string (\"paper:q_s=0.2\") or a table { name = .., key = value or \
                         [values] }",
                    ))
                }
            };
            let mut repeats = Vec::new();
            for config in configs {
                if let Some(j) = from.get(&config) {
                    repeats.push(format!("{config} (also from methods[{j}])"));
                } else {
                    from.insert(config.clone(), i + 1);
                    methods.push(config);
                    let (line, column) = line_column(self.text, entry.span().start);
                    origins.push(SpecPosition {
                        field: field.clone(),
                        line,
                        column,
                    });
                }
            }
            if !repeats.is_empty() {
                return Err(self.invalid(
                    entry.span(),
                    &field,
                    format!("repeats {}", repeats.join(", ")),
                ));
            }
            if methods.len() > MAX_METHOD_CONFIGS {
                return Err(self.invalid(
                    entry.span(),
                    &field,
                    format!("more than {MAX_METHOD_CONFIGS} method configurations in all"),
                ));
            }
        }
        Ok((methods, origins))
    }

    /// `{ name = "paper", epsilon_mm = [4, 6], q_s = 0.5 }` → one configuration per element of
    /// the cartesian product of the array parameters, keys in alphabetical order (the first
    /// slowest); `so_far` configurations precede it.
    fn method_table(
        &self,
        span: Range<usize>,
        table: &DeTable<'_>,
        field: &str,
        so_far: usize,
    ) -> Result<Vec<String>, SweepError> {
        let mut name = None;
        let mut params: Vec<(String, Vec<String>)> = Vec::new();
        for (k, v) in in_file_order(table) {
            let key: &str = k.get_ref();
            let kf = format!("{field}.{key}");
            if key == "name" {
                let s = self.string(v, &kf, "the method's name, a string")?.trim();
                check_method_text(s).map_err(|m| self.invalid(v.span(), &kf, m))?;
                name = Some(s.to_owned());
                continue;
            }
            check_method_text(key).map_err(|m| self.invalid(k.span(), &kf, m))?;
            let values = match v.get_ref() {
                DeValue::Array(a) => {
                    if a.is_empty() {
                        return Err(self.invalid(
                            v.span(),
                            &kf,
                            "an empty array sweeps nothing: give at least one value",
                        ));
                    }
                    let mut values = Vec::with_capacity(a.len());
                    for (j, x) in a.iter().enumerate() {
                        values.push(self.scalar_text(x, &format!("{kf}[{}]", j + 1))?);
                    }
                    values
                }
                _ => vec![self.scalar_text(v, &kf)?],
            };
            params.push((key.to_owned(), values));
        }
        let Some(name) = name else {
            return Err(self.parse_err(
                span,
                &format!("{field}.name"),
                "is required (the method's name, as the command line writes it)",
            ));
        };
        params.sort_by(|a, b| a.0.cmp(&b.0));
        let count = params
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()))
            .filter(|&n| n.saturating_add(so_far) <= MAX_METHOD_CONFIGS);
        let Some(count) = count else {
            return Err(self.invalid(
                span,
                field,
                format!("more than {MAX_METHOD_CONFIGS} method configurations in all"),
            ));
        };
        let mut configs = Vec::with_capacity(count);
        let mut at = vec![0usize; params.len()];
        loop {
            let mut config = name.clone();
            for (p, (key, values)) in params.iter().enumerate() {
                config.push(if p == 0 { ':' } else { ',' });
                config.push_str(key);
                config.push('=');
                config.push_str(&values[at[p]]);
            }
            configs.push(config);
            // The next combination: the last parameter varies fastest.
            let mut p = params.len();
            loop {
                if p == 0 {
                    return Ok(configs);
                }
                p -= 1;
                at[p] += 1;
                if at[p] < params[p].1.len() {
                    break;
                }
                at[p] = 0;
            }
        }
    }

    /// A method parameter's value as the command line writes it.
    fn scalar_text(&self, v: &Value<'_>, field: &str) -> Result<String, SweepError> {
        const SCALAR: &str = "an integer, a float, a boolean or a string";
        let text = match v.get_ref() {
            DeValue::Integer(_) => self.integer(v, field, SCALAR)?.to_string(),
            DeValue::Float(_) => self.number(v, field, SCALAR)?.to_string(),
            DeValue::Boolean(b) => b.to_string(),
            DeValue::String(s) => s.to_string(),
            _ => return Err(self.wrong_type(v, field, SCALAR)),
        };
        check_method_text(&text).map_err(|m| self.invalid(v.span(), field, m))?;
        Ok(text)
    }

    /// `[grid]`: each key an axis, in [`GridKey::ALL`] order.
    fn grid(&self, v: &Value<'_>) -> Result<Vec<GridAxis>, SweepError> {
        let DeValue::Table(table) = v.get_ref() else {
            return Err(self.wrong_type(v, "grid", "a table"));
        };
        let mut axes: BTreeMap<GridKey, GridAxis> = BTreeMap::new();
        for (k, list) in in_file_order(table) {
            let Some(key) = GridKey::parse(k.get_ref()) else {
                return Err(self.parse_err(
                    k.span(),
                    &format!("grid.{}", k.get_ref()),
                    format!("unknown key; expected one of {}", GridKey::all_names()),
                ));
            };
            let field = format!("grid.{}", key.name());
            let expected = format!("an array of values, each {}", key.kind().expected());
            let items = self.array(list, &field, &expected)?;
            if items.is_empty() {
                return Err(self.invalid(
                    list.span(),
                    &field,
                    "an empty array sweeps nothing: give at least one value",
                ));
            }
            let mut values: Vec<GridValue> = Vec::with_capacity(items.len());
            for (j, x) in items.iter().enumerate() {
                let f = format!("{field}[{}]", j + 1);
                let value = self.grid_value(key.kind(), x, &f)?;
                let cell = value.to_cell();
                if let Some(i) = values.iter().position(|v| v.to_cell() == cell) {
                    return Err(self.invalid(
                        x.span(),
                        &f,
                        format!("{cell} repeats {field}[{}]", i + 1),
                    ));
                }
                values.push(value);
            }
            axes.insert(key, GridAxis { key, values });
        }
        Ok(axes.into_values().collect())
    }

    fn grid_value(&self, kind: ValueKind, v: &Value<'_>, f: &str) -> Result<GridValue, SweepError> {
        let invalid = |m: String| self.invalid(v.span(), f, m);
        match kind {
            ValueKind::PositiveInt => {
                let x = self.integer(v, f, kind.expected())?;
                check_positive_int(x).map(GridValue::Int).map_err(invalid)
            }
            ValueKind::NonNegative | ValueKind::Positive => {
                let x = self.number(v, f, kind.expected())?;
                check_number(kind, x).map(GridValue::Float).map_err(invalid)
            }
            ValueKind::Preset => {
                let name = self.string(v, f, kind.expected())?;
                check_preset(name).map(GridValue::Text).map_err(invalid)
            }
            ValueKind::LoadCells => {
                let name = self.string(v, f, kind.expected())?;
                check_load_cells(name).map(GridValue::Text).map_err(invalid)
            }
            ValueKind::Controller => {
                let name = self.string(v, f, kind.expected())?;
                check_controller(name).map(GridValue::Text).map_err(invalid)
            }
            ValueKind::Fault => {
                let name = self.string(v, f, kind.expected())?;
                check_fault(name).map(GridValue::Text).map_err(invalid)
            }
            ValueKind::Compliance => match v.get_ref() {
                DeValue::String(s) if s == "rigid" => Ok(GridValue::Compliance(None)),
                DeValue::String(s) => {
                    Err(invalid(format!("must be {}, got {s:?}", kind.expected())))
                }
                DeValue::Table(t) => self.compliance(v.span(), t, f),
                _ => Err(self.wrong_type(v, f, kind.expected())),
            },
            ValueKind::LineFriction => match v.get_ref() {
                DeValue::String(s) => check_line_friction_name(s).map_err(invalid),
                DeValue::Integer(_) | DeValue::Float(_) => {
                    let x = self.number(v, f, kind.expected())?;
                    check_line_friction(x).map_err(invalid)
                }
                _ => Err(self.wrong_type(v, f, kind.expected())),
            },
        }
    }

    /// `{ stiffness_n_m = 50, damping_n_s_m = 0.5 }` (damping 0 when left out).
    fn compliance(
        &self,
        span: Range<usize>,
        table: &DeTable<'_>,
        f: &str,
    ) -> Result<GridValue, SweepError> {
        let (mut stiffness, mut damping) = (None, 0.0);
        for (k, v) in in_file_order(table) {
            let kf = format!("{f}.{}", k.get_ref());
            let kind = match k.get_ref().as_ref() {
                "stiffness_n_m" => ValueKind::Positive,
                "damping_n_s_m" => ValueKind::NonNegative,
                _ => {
                    return Err(self.parse_err(
                        k.span(),
                        &kf,
                        "unknown key; expected stiffness_n_m (N/m), damping_n_s_m (N·s/m)",
                    ))
                }
            };
            let x = self.number(v, &kf, kind.expected())?;
            let x = check_number(kind, x).map_err(|m| self.invalid(v.span(), &kf, m))?;
            if kind == ValueKind::Positive {
                stiffness = Some(x);
            } else {
                damping = x;
            }
        }
        let Some(stiffness) = stiffness else {
            return Err(self.parse_err(
                span,
                &format!("{f}.stiffness_n_m"),
                "is required (N/m; or write \"rigid\")",
            ));
        };
        check_compliance(stiffness, damping)
            .map(|c| GridValue::Compliance(Some(c)))
            .map_err(|m| self.invalid(span, f, m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Compliance;

    fn parse(text: &str) -> Result<SweepSpec, SweepError> {
        SweepSpec::from_toml_str(text, Path::new("spec.toml"))
    }

    /// The error message of `text`, which must not parse.
    fn error(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    const HEAD: &str = "scenes = [\"single-seg1\"]\nseeds = \"1..2\"\nmethods = [\"paper\"]\n";

    #[test]
    fn a_full_spec_is_read_field_by_field() {
        let text = r#"
scenes = ["single-seg1", "free-motion", "my/scene.toml"]
seeds = "1..30"
methods = [
  "paper",
  " paper:q_s=0.2 ",
  { name = "paper", epsilon_mm = [4, 6.5, 8.0], q_s = 0.5, gate = true, mode = "x" },
]
[grid]
fault_deg = [1]
fault_mm = [2, 5]
fault = ["none", " jump"]
tip_payload_g = [0, 20]
controller = ["open-loop", "tiered"]
compliance = ["rigid", { stiffness_n_m = 50, damping_n_s_m = 0.5 }, { stiffness_n_m = 20 }]
friction = [0.2, 0.5]
load_cells = ["none", "Ideal"]
line_friction = [0, "robot", 0.3]
jitter_deg = [0.05]
jitter_mm = [0.1, 0.3]
preset = ["TrakSTAR", "aurora"]
speed = [0.5, 1, 2.0]
hit_at_s = [2.5, 3]
hit_disk = [3, 5]
hit_segment = [1, 2]
"#;
        let spec = parse(text).unwrap();
        assert_eq!(spec.scenes, ["single-seg1", "free-motion", "my/scene.toml"]);
        assert_eq!(spec.seeds, (1..=30).collect::<Vec<u64>>());
        assert_eq!(
            spec.methods,
            [
                "paper",
                "paper:q_s=0.2",
                "paper:epsilon_mm=4,gate=true,mode=x,q_s=0.5",
                "paper:epsilon_mm=6.5,gate=true,mode=x,q_s=0.5",
                "paper:epsilon_mm=8,gate=true,mode=x,q_s=0.5",
            ]
        );
        // GridKey::ALL order, whatever the file's.
        assert_eq!(spec.grid_keys(), GridKey::ALL);
        let values = |k: GridKey| {
            spec.grid
                .iter()
                .find(|a| a.key == k)
                .unwrap()
                .values
                .clone()
        };
        use GridValue::{Float, Int, Text};
        assert_eq!(values(GridKey::HitSegment), [Int(1), Int(2)]);
        assert_eq!(values(GridKey::HitDisk), [Int(3), Int(5)]);
        assert_eq!(values(GridKey::HitAtS), [Float(2.5), Float(3.0)]);
        assert_eq!(values(GridKey::Speed), [Float(0.5), Float(1.0), Float(2.0)]);
        // Preset names in their canonical spelling.
        assert_eq!(
            values(GridKey::Preset),
            [Text("trakstar".into()), Text("aurora".into())]
        );
        assert_eq!(values(GridKey::JitterMm), [Float(0.1), Float(0.3)]);
        assert_eq!(values(GridKey::JitterDeg), [Float(0.05)]);
        assert_eq!(values(GridKey::Friction), [Float(0.2), Float(0.5)]);
        assert_eq!(
            values(GridKey::LoadCells),
            [Text("none".into()), Text("ideal".into())]
        );
        assert_eq!(
            values(GridKey::LineFriction),
            [Float(0.0), Text("robot".into()), Float(0.3)]
        );
        assert_eq!(
            values(GridKey::Controller),
            [Text("open-loop".into()), Text("tiered".into())]
        );
        assert_eq!(values(GridKey::TipPayloadG), [Float(0.0), Float(20.0)]);
        assert_eq!(
            values(GridKey::Fault),
            [Text("none".into()), Text("jump".into())]
        );
        let soft = |k: f64, c: f64| {
            GridValue::Compliance(Some(Compliance {
                stiffness_n_m: k,
                damping_n_s_m: c,
            }))
        };
        assert_eq!(
            values(GridKey::Compliance),
            [
                GridValue::Compliance(None),
                soft(50.0, 0.5),
                soft(20.0, 0.0)
            ]
        );
    }

    #[test]
    fn the_grid_is_optional_and_may_be_empty() {
        assert_eq!(parse(HEAD).unwrap().grid, []);
        assert_eq!(parse(&format!("{HEAD}[grid]\n")).unwrap().grid, []);
        let spec = parse(&format!("{HEAD}grid = {{ speed = [2] }}\n")).unwrap();
        assert_eq!(spec.grid_keys(), [GridKey::Speed]);
    }

    #[test]
    fn seeds_are_an_inclusive_range_or_a_list() {
        let seeds = |s: &str| {
            parse(&format!(
                "scenes = [\"a\"]\nmethods = [\"paper\"]\nseeds = {s}\n"
            ))
            .map(|spec| spec.seeds)
        };
        assert_eq!(seeds("\"1..3\"").unwrap(), [1, 2, 3]);
        assert_eq!(seeds("\" 7 .. 7 \"").unwrap(), [7]);
        assert_eq!(seeds("\"0..1\"").unwrap(), [0, 1]);
        // A list keeps its order.
        assert_eq!(seeds("[9, 1, 5]").unwrap(), [9, 1, 5]);
        assert_eq!(seeds("[0]").unwrap(), [0]);
        for bad in [
            "\"5..1\"",
            "\"1..\"",
            "\"a..3\"",
            "\"1-3\"",
            "\"-1..3\"",
            "[]",
            "[1, 1]",
            "[-1]",
        ] {
            assert!(
                matches!(seeds(bad), Err(SweepError::Invalid { .. })),
                "{bad}: {:?}",
                seeds(bad)
            );
        }
        for bad in ["[1.5]", "3", "[\"1\"]"] {
            assert!(matches!(seeds(bad), Err(SweepError::Parse { .. })), "{bad}");
        }
    }

    #[test]
    fn method_tables_expand_in_alphabetical_key_order_the_first_slowest() {
        let text = "scenes = [\"a\"]\nseeds = [1]\n\
                    methods = [{ name = \"paper\", q_s = [0.2, 0.5], epsilon_mm = [4, 6] }]\n";
        assert_eq!(
            parse(text).unwrap().methods,
            [
                "paper:epsilon_mm=4,q_s=0.2",
                "paper:epsilon_mm=4,q_s=0.5",
                "paper:epsilon_mm=6,q_s=0.2",
                "paper:epsilon_mm=6,q_s=0.5",
            ]
        );
        // No parameters: no colon; an array of tables is the same list.
        let text = "scenes = [\"a\"]\nseeds = [1]\n[[methods]]\nname = \"paper\"\n\
                    [[methods]]\nname = \"other\"\nk = [1, 2]\n";
        assert_eq!(
            parse(text).unwrap().methods,
            ["paper", "other:k=1", "other:k=2"]
        );
    }

    #[test]
    fn errors_name_the_file_line_column_and_field() {
        // Unknown keys, at the key.
        assert_eq!(
            error(&format!("{HEAD}bogus = 1\n")),
            "spec.toml:4:1: bogus: unknown key; expected one of scenes, seeds, methods, grid"
        );
        let e = error(&format!("{HEAD}[grid]\nspeed = [1]\nhit_dsk = [1]\n"));
        assert!(
            e.starts_with("spec.toml:6:1: grid.hit_dsk: unknown key; expected one of hit_segment"),
            "{e}"
        );
        // Out of range, at the element.
        let e = parse(&format!("{HEAD}[grid]\nhit_disk = [3, 0]\n")).unwrap_err();
        assert!(matches!(e, SweepError::Invalid { .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "spec.toml:5:16: grid.hit_disk[2]: must be a positive integer, got 0"
        );
        assert_eq!(
            error("scenes = [\"a\"]\nmethods = [\"paper\"]\nseeds = \"5..1\"\n"),
            "spec.toml:3:9: seeds: the range 5..1 is empty: its first seed must not exceed its last"
        );
        assert_eq!(
            error(&format!("{HEAD}[grid]\njitter_mm = [0.1, -0.2]\n")),
            "spec.toml:5:19: grid.jitter_mm[2]: must be zero or a positive number, got -0.2"
        );
        assert_eq!(
            error(&format!("{HEAD}[grid]\nline_friction = [0.1, 1.2]\n")),
            "spec.toml:5:23: grid.line_friction[2]: must be \"off\", \"robot\" or a Coulomb \
             coefficient in [0, 1], got 1.2"
        );
        assert_eq!(
            error(&format!("{HEAD}[grid]\nline_friction = [\"on\"]\n")),
            "spec.toml:5:18: grid.line_friction[1]: must be \"off\", \"robot\" or a Coulomb \
             coefficient in [0, 1], got \"on\""
        );
        assert_eq!(
            error(&format!("{HEAD}[grid]\nfriction = []\n")),
            "spec.toml:5:12: grid.friction: an empty array sweeps nothing: give at least one value"
        );
        assert_eq!(
            error("seeds = [1]\nmethods = [\"paper\"]\nscenes = [\"a\", \"b\", \"a\"]\n"),
            "spec.toml:3:21: scenes[3]: \"a\" repeats scenes[1]"
        );
        // A wrong type is a parse error, with the field.
        let e = parse(&format!("{HEAD}[grid]\nhit_segment = [1, 2.5]\n")).unwrap_err();
        assert!(matches!(e, SweepError::Parse { .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "spec.toml:5:19: grid.hit_segment[2]: expected a positive integer, got a float"
        );
        // TOML syntax.
        let e = parse("scenes = [\n").unwrap_err();
        assert!(
            matches!(
                e,
                SweepError::Parse {
                    line: 1,
                    column: 11,
                    ..
                }
            ),
            "{e:?}"
        );
    }

    #[test]
    fn more_refusals() {
        let with_methods =
            |m: &str| error(&format!("scenes = [\"a\"]\nseeds = [1]\nmethods = {m}\n"));
        let e = with_methods("[\"paper:q_s=0.2\", { name = \"paper\", q_s = [0.5, 0.2] }]");
        assert_eq!(
            e,
            "spec.toml:3:29: methods[2]: repeats paper:q_s=0.2 (also from methods[1])"
        );
        let e = with_methods("[{ name = \"paper\", mode = \"a,b\" }]");
        assert!(
            e.starts_with("spec.toml:3:37: methods[1].mode: must not contain ','"),
            "{e}"
        );
        let e = with_methods("[{ name = \"paper\", q_s = [] }]");
        assert!(
            e.contains("methods[1].q_s: an empty array sweeps nothing"),
            "{e}"
        );
        let e = with_methods("[{ q_s = 1 }]");
        assert!(e.contains("methods[1].name: is required"), "{e}");
        let e = with_methods("[{ name = \"paper\", q = [[1]] }]");
        assert!(
            e.contains("methods[1].q[1]: expected an integer, a float"),
            "{e}"
        );
        assert!(with_methods("[]").contains("methods: needs at least one"));
        assert!(with_methods("[\" \"]").contains("methods[1]: must not be empty"));

        let missing = error("scenes = [\"a\"]\nseeds = [1]\n");
        assert_eq!(
            missing.split(" (").next().unwrap(),
            "spec.toml:1:1: methods: is required"
        );

        let grid = |g: &str| error(&format!("{HEAD}[grid]\n{g}\n"));
        assert!(grid("preset = [\"polaris\"]").contains("grid.preset[1]: unknown tracker preset"));
        assert!(grid("speed = [0]").contains("grid.speed[1]: must be a positive number, got 0"));
        assert!(grid("speed = [1, 1.0]").contains("grid.speed[2]: 1 repeats grid.speed[1]"));
        assert!(grid("speed = 2").contains("grid.speed: expected an array"));
        assert!(grid("compliance = [\"soft\"]").contains("grid.compliance[1]: must be \"rigid\""));
        assert!(grid("compliance = [{ stiffness_n_m = 0 }]")
            .contains("grid.compliance[1].stiffness_n_m: must be a positive number"));
        assert!(grid("compliance = [{ damping_n_s_m = 1 }]")
            .contains("grid.compliance[1].stiffness_n_m: is required"));
        assert!(grid("compliance = [{ stiffness_n_m = 1, k = 2 }]")
            .contains("grid.compliance[1].k: unknown key"));
    }
}
