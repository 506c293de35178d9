//! `[[obstacle]]`: a hit rod or wall placed on the robot's path, or an explicit shape (rod, box, sphere,
//! half-space, mesh); also the inline tables of `axode shape --obstacle`.

use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use crate::math::Vec3;
use crate::robot::Robot;
use crate::sim::{Compliance, Obstacle, ObstacleShape};

use super::ctx::{Ctx, MM};
use crate::scenario::error::ScenarioError;
use crate::scenario::model::{HitShape, ObstacleSpec};
use crate::scenario::schema::{RawCompliance, RawHit, RawObstacle, RawShapeKind};
use crate::text_pos::SpannedChecks;

/// Default radius of a rod (hit or explicit), mm: the paper's carbon-fibre tube.
const DEFAULT_ROD_RADIUS_MM: f64 = 3.0;
/// Default length of a hit rod, mm: long enough to cross the robot's whole workspace width.
const DEFAULT_HIT_LENGTH_MM: f64 = 60.0;
/// Default side of a hit wall's square face, mm: wider than the robot's reach across its
/// motion (two 8 mm disks and their spread along a bent segment), narrow enough to stay clear
/// of the robot's earlier path (checked by the scenes' tests).
const DEFAULT_WALL_SIDE_MM: f64 = 80.0;
/// Thickness of a hit wall, mm: only its face is ever touched; thick enough that no disk can
/// tunnel through it in a step.
const WALL_THICKNESS_MM: f64 = 10.0;
/// Default Coulomb friction of an obstacle.
const DEFAULT_FRICTION: f64 = 0.5;
/// Default mesh scale: mesh files are in millimetres.
const DEFAULT_MESH_SCALE: f64 = 1e-3;

/// The explicit obstacle written as the inline table `table` of a scene's `[[obstacle]]` keys
/// (`kind = "rod", a_mm = [0, 10, 40], b_mm = [0, -10, 40]`), the `index`-th of `earlier.len() + 1`,
/// checked and defaulted exactly as in a scene (mesh paths against the current directory).
/// Errors name `origin` with the column inside `table`.
pub(crate) fn inline_obstacle(
    table: &str,
    origin: &Path,
    robot: &Robot,
    earlier: &[ObstacleSpec],
) -> Result<Obstacle, ScenarioError> {
    const OPEN: &str = "obstacle = [{ ";
    let text = format!("{OPEN}{table} }}]");
    let in_table = |mut e: ScenarioError| {
        if let ScenarioError::Parse { column, .. } | ScenarioError::Invalid { column, .. } = &mut e
        {
            *column = column.saturating_sub(OPEN.len()).max(1);
        }
        e
    };
    let raw = crate::scenario::schema::parse(&text, origin).map_err(in_table)?;
    let cx = Ctx {
        text: &text,
        path: origin,
    };
    let o = raw.obstacle.first().expect("the text holds one table");
    if let Some(hit) = &o.get_ref().hit {
        return Err(in_table(
            cx.err(
                hit.span(),
                "obstacle[1].hit",
                "a hit rod is placed on a scene's trajectory; give an explicit kind = \"rod\" here"
                    .into(),
            ),
        ));
    }
    let i = earlier.len() + 1;
    match obstacle(&cx, o, i, robot, f64::INFINITY, Path::new(""), earlier).map_err(in_table)? {
        ObstacleSpec::Explicit(obstacle) => Ok(obstacle),
        ObstacleSpec::Hit { .. } => unreachable!("hit tables are refused above"),
    }
}

fn compliance(cx: &Ctx<'_>, c: &RawCompliance, f: &str) -> Result<Compliance, ScenarioError> {
    Ok(Compliance {
        stiffness_n_m: cx.positive(&c.stiffness_n_m, &format!("{f}.stiffness_n_m"))?,
        damping_n_s_m: match &c.damping_n_s_m {
            Some(d) => cx.non_negative(d, &format!("{f}.damping_n_s_m"))?,
            None => 0.0,
        },
    })
}

/// The `i`-th `[[obstacle]]` (1-based); `earlier` are the obstacles already accepted.
pub(super) fn obstacle(
    cx: &Ctx<'_>,
    o: &Spanned<RawObstacle>,
    i: usize,
    robot: &Robot,
    duration_s: f64,
    base_dir: &Path,
    earlier: &[ObstacleSpec],
) -> Result<ObstacleSpec, ScenarioError> {
    let raw = o.get_ref();
    let t = Table {
        cx,
        raw,
        i,
        span: o.span(),
    };

    let name = match &raw.name {
        Some(nm) => {
            let s = nm.get_ref().trim();
            if s.is_empty() {
                return Err(cx.err(nm.span(), &t.f("name"), "must not be empty".into()));
            }
            if let Some(j) = earlier.iter().position(|e| e.name() == s) {
                return Err(cx.err(
                    nm.span(),
                    &t.f("name"),
                    format!("the name {s:?} is already used by obstacle[{}]", j + 1),
                ));
            }
            s.to_owned()
        }
        None => format!("obstacle-{i}"),
    };

    let friction = match &raw.friction {
        Some(v) => cx.non_negative(v, &t.f("friction"))?,
        None => DEFAULT_FRICTION,
    };
    let compliance = match &raw.compliance {
        Some(c) => Some(compliance(cx, c.get_ref(), &t.f("compliance"))?),
        None => None,
    };

    match (&raw.hit, &raw.kind) {
        (Some(h), Some(k)) if *k.get_ref() == RawShapeKind::Wall => hit(
            &t,
            h.get_ref(),
            robot,
            duration_s,
            name,
            friction,
            compliance,
            true,
        ),
        (None, Some(k)) if *k.get_ref() == RawShapeKind::Wall => Err(cx.err(
            k.span(),
            &t.f("kind"),
            "a wall is placed on the robot's path: give hit = { segment, disk, at_s } with it \
             (for a wall at a place of your own, use kind = \"box\" or \"half-space\")"
                .into(),
        )),
        (Some(_), Some(k)) => Err(cx.err(
            k.span(),
            &t.f("kind"),
            "give either hit = { .. } (a rod placed on the robot's path, or a wall with \
             kind = \"wall\") or kind = \"..\" (an explicit shape), not both"
                .into(),
        )),
        (None, None) => Err(cx.err(
            o.span(),
            &format!("obstacle[{i}]"),
            "needs either hit = { segment, disk, at_s } or kind = \"rod\" | \"box\" | \
             \"sphere\" | \"half-space\" | \"mesh\""
                .into(),
        )),
        (Some(h), None) => hit(
            &t,
            h.get_ref(),
            robot,
            duration_s,
            name,
            friction,
            compliance,
            false,
        ),
        (None, Some(kind)) => {
            let context = format!("kind = \"{}\"", kind.get_ref().as_str());
            let shape = match *kind.get_ref() {
                RawShapeKind::Rod => rod(&t, &context)?,
                RawShapeKind::Box => box_shape(&t, &context)?,
                RawShapeKind::Sphere => sphere(&t, &context)?,
                RawShapeKind::HalfSpace => half_space(&t, &context)?,
                RawShapeKind::Mesh => mesh(&t, &context, base_dir)?,
                RawShapeKind::Wall => unreachable!("a wall without hit is refused above"),
            };
            Ok(ObstacleSpec::Explicit(Obstacle {
                name,
                shape,
                friction,
                compliance,
            }))
        }
    }
}

/// One `[[obstacle]]` table under check: its keys, its 1-based index `i` (for field names) and
/// its span (where a missing key is reported).
struct Table<'t, 'c> {
    cx: &'t Ctx<'c>,
    raw: &'t RawObstacle,
    i: usize,
    span: Range<usize>,
}

impl Table<'_, '_> {
    /// The field name `obstacle[i].key`.
    fn f(&self, key: &str) -> String {
        format!("obstacle[{}].{key}", self.i)
    }

    /// Refuses the first shape key (in schema order) that is given but not in `allowed`, the
    /// keys the variant described by `context` may carry.
    fn check_keys(&self, allowed: &[&str], context: &str) -> Result<(), ScenarioError> {
        let raw = self.raw;
        let keys: [(&str, Option<Range<usize>>); 11] = [
            ("a_mm", raw.a_mm.as_ref().map(Spanned::span)),
            ("b_mm", raw.b_mm.as_ref().map(Spanned::span)),
            ("radius_mm", raw.radius_mm.as_ref().map(Spanned::span)),
            ("length_mm", raw.length_mm.as_ref().map(Spanned::span)),
            ("center_mm", raw.center_mm.as_ref().map(Spanned::span)),
            (
                "half_extents_mm",
                raw.half_extents_mm.as_ref().map(Spanned::span),
            ),
            ("rotation_deg", raw.rotation_deg.as_ref().map(Spanned::span)),
            ("point_mm", raw.point_mm.as_ref().map(Spanned::span)),
            ("normal", raw.normal.as_ref().map(Spanned::span)),
            ("path", raw.path.as_ref().map(Spanned::span)),
            ("position_mm", raw.position_mm.as_ref().map(Spanned::span)),
        ];
        let scale = ("scale", raw.scale.as_ref().map(Spanned::span));
        for (key, span) in keys.into_iter().chain([scale]) {
            if let Some(span) = span {
                if !allowed.contains(&key) {
                    return Err(self.cx.err(
                        span,
                        &self.f(key),
                        format!("does not apply to {context}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The 3-vector `key`, required for `context`.
    fn need3(
        &self,
        v: &Option<Spanned<[f64; 3]>>,
        key: &str,
        context: &str,
    ) -> Result<Vec3, ScenarioError> {
        match v {
            Some(v) => self.cx.finite3(v, &self.f(key)),
            None => {
                Err(self
                    .cx
                    .missing(self.span.clone(), &self.f(key), &format!(" for {context}")))
            }
        }
    }

    /// `rotation_deg` in rad, zero when absent.
    fn rotation(&self) -> Result<Vec3, ScenarioError> {
        match &self.raw.rotation_deg {
            Some(v) => self.cx.rotation(v, &self.f("rotation_deg")),
            None => Ok(Vec3::zeros()),
        }
    }

    /// A rod's `radius_mm` in m (hit or explicit), [`DEFAULT_ROD_RADIUS_MM`] when absent.
    fn rod_radius_m(&self) -> Result<f64, ScenarioError> {
        let radius_mm = match &self.raw.radius_mm {
            Some(v) => self.cx.positive(v, &self.f("radius_mm"))?,
            None => DEFAULT_ROD_RADIUS_MM,
        };
        Ok(radius_mm * MM)
    }
}

/// `hit = { segment, disk, at_s }`: a rod (or, for `wall`, a wall) to be placed on the
/// robot's free path, its disk a disk of `robot` and its instant within the scene's
/// `duration_s`.
#[allow(clippy::too_many_arguments)] // the table's checked keys, one by one
fn hit(
    t: &Table<'_, '_>,
    h: &RawHit,
    robot: &Robot,
    duration_s: f64,
    name: String,
    friction: f64,
    compliance: Option<Compliance>,
    wall: bool,
) -> Result<ObstacleSpec, ScenarioError> {
    let cx = t.cx;
    if wall {
        t.check_keys(&["length_mm"], "a hit wall (kind = \"wall\")")?;
    } else {
        t.check_keys(&["radius_mm", "length_mm"], "a hit rod (hit = { .. })")?;
    }
    let n = robot.n_segments();
    let segment = cx.int_in(
        &h.segment,
        &t.f("hit.segment"),
        1,
        n,
        &format!("a segment of the robot, 1 to {n}"),
    )?;
    let disks = robot.segments[segment - 1].disks;
    let disk = cx.int_in(
        &h.disk,
        &t.f("hit.disk"),
        1,
        disks,
        &format!("a disk of segment {segment}, 1 to {disks} (0 is its base)"),
    )?;
    let at_s = cx.non_negative(&h.at_s, &t.f("hit.at_s"))?;
    if at_s > duration_s {
        return Err(cx.err(
            h.at_s.span(),
            &t.f("hit.at_s"),
            format!("must be within the scene's duration_s = {duration_s} s, got {at_s}"),
        ));
    }
    let length_mm = match &t.raw.length_mm {
        Some(v) => cx.positive(v, &t.f("length_mm"))?,
        None if wall => DEFAULT_WALL_SIDE_MM,
        None => DEFAULT_HIT_LENGTH_MM,
    };
    let shape = if wall {
        HitShape::Wall {
            side_m: length_mm * MM,
            thickness_m: WALL_THICKNESS_MM * MM,
        }
    } else {
        HitShape::Rod {
            radius_m: t.rod_radius_m()?,
            length_m: length_mm * MM,
        }
    };
    Ok(ObstacleSpec::Hit {
        name,
        segment,
        disk,
        at_s,
        shape,
        friction,
        compliance,
    })
}

/// `kind = "rod"`: two distinct ends and a radius.
fn rod(t: &Table<'_, '_>, context: &str) -> Result<ObstacleShape, ScenarioError> {
    let raw = t.raw;
    t.check_keys(&["a_mm", "b_mm", "radius_mm"], context)?;
    let a = t.need3(&raw.a_mm, "a_mm", context)?;
    let b = t.need3(&raw.b_mm, "b_mm", context)?;
    if a == b {
        let span = raw.b_mm.as_ref().map_or(t.span.clone(), Spanned::span);
        return Err(t.cx.err(
            span,
            &t.f("b_mm"),
            format!(
                "a rod needs two distinct ends, both are {:?}",
                [a.x, a.y, a.z]
            ),
        ));
    }
    Ok(ObstacleShape::Rod {
        a_m: a * MM,
        b_m: b * MM,
        radius_m: t.rod_radius_m()?,
    })
}

/// `kind = "box"`: a centre, positive half-extents and a rotation.
fn box_shape(t: &Table<'_, '_>, context: &str) -> Result<ObstacleShape, ScenarioError> {
    let raw = t.raw;
    t.check_keys(&["center_mm", "half_extents_mm", "rotation_deg"], context)?;
    let center = t.need3(&raw.center_mm, "center_mm", context)?;
    let half = t.need3(&raw.half_extents_mm, "half_extents_mm", context)?;
    if let Some(h) = &raw.half_extents_mm {
        if !half.iter().all(|&x| x > 0.0) {
            return Err(t.cx.err(
                h.span(),
                &t.f("half_extents_mm"),
                format!("must be three positive numbers, got {:?}", h.get_ref()),
            ));
        }
    }
    Ok(ObstacleShape::Box {
        center_m: center * MM,
        half_extents_m: half * MM,
        rotation_rad: t.rotation()?,
    })
}

/// `kind = "sphere"`: a centre and a radius.
fn sphere(t: &Table<'_, '_>, context: &str) -> Result<ObstacleShape, ScenarioError> {
    let raw = t.raw;
    t.check_keys(&["center_mm", "radius_mm"], context)?;
    let center = t.need3(&raw.center_mm, "center_mm", context)?;
    let radius_mm = match &raw.radius_mm {
        Some(v) => t.cx.positive(v, &t.f("radius_mm"))?,
        None => {
            return Err(t.cx.missing(
                t.span.clone(),
                &t.f("radius_mm"),
                &format!(" for {context}"),
            ))
        }
    };
    Ok(ObstacleShape::Sphere {
        center_m: center * MM,
        radius_m: radius_mm * MM,
    })
}

/// `kind = "half-space"`: a point on the boundary and the outward normal (normalized here).
fn half_space(t: &Table<'_, '_>, context: &str) -> Result<ObstacleShape, ScenarioError> {
    let raw = t.raw;
    t.check_keys(&["point_mm", "normal"], context)?;
    let point = t.need3(&raw.point_mm, "point_mm", context)?;
    let normal = t.need3(&raw.normal, "normal", context)?;
    let len = normal.norm();
    if !(len > 0.0 && len.is_finite()) {
        let span = raw.normal.as_ref().map_or(t.span.clone(), Spanned::span);
        return Err(t.cx.err(
            span,
            &t.f("normal"),
            "must be a non-zero vector (the outward normal)".into(),
        ));
    }
    Ok(ObstacleShape::HalfSpace {
        point_m: point * MM,
        normal: normal / len,
    })
}

/// `kind = "mesh"`: an existing .obj or .stl file (relative to `base_dir`), placed, rotated
/// and scaled.
fn mesh(t: &Table<'_, '_>, context: &str, base_dir: &Path) -> Result<ObstacleShape, ScenarioError> {
    let (cx, raw) = (t.cx, t.raw);
    t.check_keys(&["path", "position_mm", "rotation_deg", "scale"], context)?;
    let Some(p) = &raw.path else {
        return Err(cx.missing(
            t.span.clone(),
            &t.f("path"),
            &format!(" for {context} (an .obj or .stl file)"),
        ));
    };
    let mesh = base_dir.join(p.get_ref());
    let ext = mesh
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("obj" | "stl")) {
        return Err(cx.err(
            p.span(),
            &t.f("path"),
            format!("must be an .obj or .stl file, got {:?}", p.get_ref()),
        ));
    }
    if !mesh.is_file() {
        return Err(cx.err(
            p.span(),
            &t.f("path"),
            format!(
                "no mesh file {} (the path is relative to the scene file's directory)",
                mesh.display()
            ),
        ));
    }
    let position = match &raw.position_mm {
        Some(v) => cx.finite3(v, &t.f("position_mm"))?,
        None => Vec3::zeros(),
    };
    let scale = match &raw.scale {
        Some(v) => cx.positive(v, &t.f("scale"))?,
        None => DEFAULT_MESH_SCALE,
    };
    Ok(ObstacleShape::Mesh {
        path: mesh,
        position_m: position * MM,
        rotation_rad: t.rotation()?,
        scale,
    })
}
