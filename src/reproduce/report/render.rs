//! The Markdown of the report, rendered from the templates in `src/reproduce/templates/`
//! (embedded, so the binary needs no file beside it) with the facts of a [`ReportView`].
//!
//! The templates hold the prose and decide, from the view's booleans and enums, what is said;
//! the view holds the numbers, unformatted. Numbers are formatted by the filters below, so
//! that a number reads the same wherever it appears:
//!
//! - `fixed(n)`: n decimals, "–" for none (`{{ x|fixed(2) }}`);
//! - `sub`: a segment number as a subscript (μ`{{ k|sub }}` → μ₂);
//! - `arrows`: a list joined by " → ", "none" when empty (detection orders);
//! - `or_list`: "2", "2 or 3", "1, 2 or 3".
//!
//! Undefined names are errors (not empty text), so a misspelt field fails the unit tests
//! rather than vanishing from the report.

use super::view::{ReportView, SensorView};
use minijinja::{AutoEscape, Environment, UndefinedBehavior, Value};

/// Every template, by the name the others include or import it by.
const TEMPLATES: [(&str, &str); 16] = [
    ("report.md", include_str!("../templates/report.md")),
    ("macros.md", include_str!("../templates/macros.md")),
    ("header.md", include_str!("../templates/header.md")),
    ("glance.md", include_str!("../templates/glance.md")),
    ("fig4.md", include_str!("../templates/fig4.md")),
    ("smd_figure.md", include_str!("../templates/smd_figure.md")),
    ("notes.md", include_str!("../templates/notes.md")),
    ("order.md", include_str!("../templates/order.md")),
    ("fig11.md", include_str!("../templates/fig11.md")),
    ("table.md", include_str!("../templates/table.md")),
    ("a3a4.md", include_str!("../templates/a3a4.md")),
    ("tiered.md", include_str!("../templates/tiered.md")),
    (
        "kastner_wall.md",
        include_str!("../templates/kastner_wall.md"),
    ),
    ("desectbot.md", include_str!("../templates/desectbot.md")),
    (
        "differences.md",
        include_str!("../templates/differences.md"),
    ),
    ("files.md", include_str!("../templates/files.md")),
];

/// n decimals as Rust's `{:.n$}` writes them; "–" for none.
fn fixed(v: Option<f64>, decimals: Option<usize>) -> String {
    v.map_or("–".into(), |v| {
        format!("{v:.prec$}", prec = decimals.unwrap_or(0))
    })
}

const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];

/// k as a subscript (μ₁).
fn sub(k: usize) -> String {
    k.to_string()
        .chars()
        .map(|c| SUB[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

fn strings(v: &[Value]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

/// A detection order: "1 → 2", "none".
fn arrows(v: Vec<Value>) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        strings(&v).join(" → ")
    }
}

/// "2", "2 or 3", "1, 2 or 3".
fn or_list(v: Vec<Value>) -> String {
    let s = strings(&v);
    match s.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// The environment with every template and filter.
fn environment() -> Environment<'static> {
    let mut env = Environment::new();
    env.set_trim_blocks(true);
    env.set_lstrip_blocks(true);
    env.set_keep_trailing_newline(true);
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    env.set_auto_escape_callback(|_| AutoEscape::None);
    env.add_filter("fixed", fixed);
    env.add_filter("sub", sub);
    env.add_filter("arrows", arrows);
    env.add_filter("or_list", or_list);
    for (name, source) in TEMPLATES {
        env.add_template(name, source)
            .unwrap_or_else(|e| panic!("template {name}: {e:#}"));
    }
    env
}

/// Renders one template with `context` (a section template needs only the fields it reads).
pub fn render_with<S: serde::Serialize>(
    template: &str,
    context: &S,
) -> Result<String, minijinja::Error> {
    environment().get_template(template)?.render(context)
}

/// A scene's tracker, as `macros.md` names it ("trakstar 0.50 mm 80 Hz"): for the legend of
/// Fig 4, which must match the report's text.
pub fn sensor_label(sensor: &SensorView) -> String {
    environment()
        .render_str(
            "{% from 'macros.md' import sensor %}{{ sensor(s) }}",
            minijinja::context! { s => Value::from_serialize(sensor) },
        )
        .unwrap_or_else(|e| panic!("sensor macro: {e:#}"))
}

/// The whole report.
pub fn render(view: &ReportView) -> String {
    // The templates are part of the binary and the view is plain data: a failure is a bug in
    // a template, which the tests render.
    render_with("report.md", view).unwrap_or_else(|e| panic!("report template: {e:#}"))
}

#[cfg(test)]
mod tests {
    use super::super::figure_views::Fig11View;
    use super::super::view::Span;
    use super::*;
    use crate::reproduce::figures::Repeatability;

    #[test]
    fn numbers_are_formatted_as_rust_formats_them_and_lists_read_as_prose() {
        assert_eq!(fixed(Some(2.345), Some(2)), format!("{:.2}", 2.345));
        assert_eq!(fixed(Some(0.5), Some(0)), "0");
        assert_eq!(fixed(None, Some(1)), "–");
        assert_eq!(sub(12), "₁₂");
        let v = |x: &[u32]| x.iter().map(|&k| Value::from(k)).collect::<Vec<_>>();
        assert_eq!(arrows(v(&[])), "none");
        assert_eq!(arrows(v(&[2, 1])), "2 → 1");
        assert_eq!(or_list(v(&[2])), "2");
        assert_eq!(or_list(v(&[2, 3])), "2 or 3");
        assert_eq!(or_list(v(&[1, 2, 3])), "1, 2 or 3");
    }

    #[test]
    fn every_template_compiles() {
        let env = environment();
        for (name, _) in TEMPLATES {
            env.get_template(name).unwrap();
        }
    }

    fn fig11(spread_s: f64, physics_same: bool) -> Fig11View {
        let detected = vec![2.0, 2.0 + spread_s];
        Fig11View {
            scene: "repeatability-seg2",
            description: "ten trials".into(),
            paper_account: "the instant varies by 0.07 s.",
            paper_spread_s: 0.07,
            repeatability: Repeatability {
                segment: 2,
                trials: 2,
                detected_at_s: detected.clone(),
                spread_s: Some(spread_s),
                latency_s: vec![0.5, 0.6],
                other_first: 0,
            },
            detected_span_s: Span::of(&detected),
            latency_span_s: Span::of(&[0.5, 0.6]),
            latency_median_s: Some(0.6),
            contact_span_s: Span::of(&[1.5, 1.5]),
            physics_same_in_every_trial: physics_same,
            spread_exceeds_papers: spread_s > 0.07,
        }
    }

    fn render_fig11(view: &Fig11View) -> String {
        render_with(
            "fig11.md",
            &minijinja::context! { fig11 => Value::from_serialize(view) },
        )
        .unwrap()
    }

    #[test]
    fn the_fig11_explanation_follows_the_data() {
        // Over the paper's spread: the report says so, and why.
        let wide = render_fig11(&fig11(0.2, true));
        assert!(wide.contains("spread 0.200 s (paper 0.07 s)"), "{wide}");
        assert!(wide.contains("it exceeds the paper's 0.07 s because noise resets"));
        assert!(wide.contains("the same in every trial (first contact 1.500–1.500 s)"));
        // Within it: no such claim.
        let narrow = render_fig11(&fig11(0.05, true));
        assert!(narrow.contains("spread 0.050 s"));
        assert!(!narrow.contains("exceeds"), "{narrow}");
        // With a reaction the motion differs between trials: the report must not say the
        // physics is the same, nor put the spread down to noise alone.
        let reacting = render_fig11(&fig11(0.2, false));
        assert!(!reacting.contains("the same in every trial"), "{reacting}");
        assert!(!reacting.contains("noise's effect"));
        assert!(reacting.contains("through the scene's reaction"));
    }
}

#[cfg(test)]
mod note_tests {
    use super::super::notes::{A3Move, SmdNote};
    use super::*;

    fn first_differs(proximal_max_deg: f64) -> String {
        let note = SmdNote::FirstDiffers {
            first: 1,
            paper_first: 2,
            first_at_s: Some(3.2),
            lead_s: Some(0.25),
            touched: false,
            a3: Some(A3Move {
                proximal_segments_max_deg: Some(proximal_max_deg),
                t1_s: 3.4,
                base_off_free_mm: Some(1.5),
                base_off_free_deg: Some(2.0),
                moved: proximal_max_deg > crate::reproduce::A3_MOVED_DEG,
            }),
        };
        environment()
            .render_str(
                "{% from 'notes.md' import smd_note %}{{ smd_note(n) }}",
                minijinja::context! { n => Value::from_serialize(&note) },
            )
            .unwrap()
    }

    #[test]
    fn the_soft_arm_explains_an_early_proximal_detection_only_when_the_proximal_segment_moved() {
        let moved = first_differs(3.0);
        assert!(moved.starts_with(
            "segment 1 detects first (at 3.200 s, 0.25 s before segment 2) without a contact of \
             its own: the contact on segment 2 moves the proximal segments by up to 3.00° per gap"
        ));
        assert!(
            moved.contains("the simulated arm is laterally soft"),
            "{moved}"
        );
        let still = first_differs(0.1);
        assert!(still.contains("by up to 0.10° per gap"));
        assert!(still.ends_with("(A3 table)"), "{still}");
    }
}
