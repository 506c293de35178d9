//! `[expect]`: what a run of the scene must show for `axode check` to pass.

use std::collections::BTreeSet;

use super::ctx::Ctx;
use crate::method::MethodConfig;
use crate::scenario::error::ScenarioError;
use crate::scenario::model::{Expect, MethodExpect};
use crate::scenario::schema::RawExpect;
use crate::text_pos::SpannedChecks;

pub(super) fn expect(cx: &Ctx<'_>, raw: &RawExpect, n: usize) -> Result<Expect, ScenarioError> {
    let mut e = expect_at(cx, raw, n, "expect")?;
    if let Some(m) = &raw.method {
        let mut entries: Vec<_> = m.get_ref().iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        for (key, inner) in entries {
            let field = format!("expect.method.{}", key.get_ref());
            let method = MethodConfig::parse(key.get_ref())
                .map_err(|err| cx.err(key.span(), &field, err.to_string()))?;
            if inner.get_ref().method.is_some() {
                return Err(cx.err(
                    inner.span(),
                    &field,
                    "a method's expectations hold no further methods".to_string(),
                ));
            }
            let label = method.label();
            if e.methods.iter().any(|m: &MethodExpect| m.label == label) {
                return Err(cx.err(key.span(), &field, format!("{label} is expected twice")));
            }
            e.methods.push(MethodExpect {
                label,
                expect: expect_at(cx, inner.get_ref(), n, &field)?,
            });
        }
    }
    Ok(e)
}

/// One `[expect]` table's own keys, their fields named under `prefix`.
fn expect_at(
    cx: &Ctx<'_>,
    raw: &RawExpect,
    n: usize,
    prefix: &str,
) -> Result<Expect, ScenarioError> {
    let range = format!("a segment of the robot, 1 to {n}");
    let mut detect = BTreeSet::new();
    if let Some(d) = &raw.detect {
        for (i, k) in d.get_ref().iter().enumerate() {
            let field = format!("{prefix}.detect[{}]", i + 1);
            let seg = cx.int_in(k, &field, 1, n, &range)?;
            if !detect.insert(seg) {
                return Err(cx.err(k.span(), &field, format!("segment {seg} is listed twice")));
            }
        }
    }

    let mut max_latency_s = Vec::new();
    if let Some(m) = &raw.max_latency_s {
        // In file order, so that the first broken entry is the one reported.
        let mut entries: Vec<_> = m.get_ref().iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        for (key, bound) in entries {
            let field = format!("{prefix}.max_latency_s.{}", key.get_ref());
            let seg = match key.get_ref().trim().parse::<usize>() {
                Ok(s) if (1..=n).contains(&s) => s,
                _ => {
                    return Err(cx.err(
                        key.span(),
                        &field,
                        format!("the key must be {range}, got {:?}", key.get_ref()),
                    ))
                }
            };
            if max_latency_s.iter().any(|&(s, _)| s == seg) {
                return Err(cx.err(
                    key.span(),
                    &field,
                    format!("segment {seg} has two latency bounds"),
                ));
            }
            let b = cx.positive(bound, &field)?;
            if !detect.contains(&seg) {
                return Err(cx.err(
                    key.span(),
                    &field,
                    format!(
                        "a latency bound on segment {seg} needs segment {seg} in {prefix}.detect"
                    ),
                ));
            }
            max_latency_s.push((seg, b));
        }
        max_latency_s.sort_by_key(|&(s, _)| s);
    }

    let localization_tolerance_disks = match &raw.localization_tolerance_disks {
        Some(v) => {
            Some(cx.int_at_least(v, &format!("{prefix}.localization_tolerance_disks"), 0)?)
        }
        None => None,
    };
    let no_false_detections = raw
        .no_false_detections
        .as_ref()
        .is_some_and(|b| *b.get_ref());

    Ok(Expect {
        detect: detect.into_iter().collect(),
        max_latency_s,
        localization_tolerance_disks,
        no_false_detections,
        methods: Vec::new(),
    })
}
