//! The obstacles of one trial: explicit ones as written, hit rods and walls placed in the order of their
//! instants, each where its disk will be on the path the trial actually takes.
//!
//! The earliest hit goes where the disk's free path (the constant-curvature model along the
//! trajectory, on the commanded base) is at `at_s`: before any contact the simulated robot
//! follows that path. A later hit cannot use the free path: the earlier contacts, and the
//! reaction to their detection, move the robot off it (on `multi-seg1-seg2`, a rod placed on
//! segment 2's free path was touched in 5 of 10 seeds). So each later hit is placed from a
//! look-ahead run of the same trial (same seed, same noise, same pipeline and reaction) among
//! the obstacles placed so far, stopped just after `at_s`: the rod goes where that run's
//! simulated disk is at `at_s`, moving the way it moves there. Up to the new rod's contact the
//! real trial is that run, so its disk meets the rod at `at_s`. A trial with n hits costs up to
//! n runs, the later ones shorter. Either way a rod is shortened until the path before the hit
//! kept clear of it, and one that cannot be is an error.

use super::scenario::{run_trial, RunError, Trial};
use crate::math::{Iso3, Vec3};
use crate::method::MethodConfig;
use crate::observe::RunObserver;
use crate::robot::Robot;
use crate::scenario::{HitShape, ObstacleSpec, Scenario};
use crate::sim::{
    disk_on_path, hit_rod, hit_wall, rod_across_motion, wall_across_motion, FreePath, Obstacle,
    ObstacleShape, OnBase, Snapshot,
};

/// Half the span over which a look-ahead run's disk velocity is measured, s: long enough to
/// average the disk's vibration over several physics steps, short against the trajectory.
const MOTION_HALF_SPAN_S: f64 = 0.02;

/// How long before its instant a hit may first be touched, s: the disk closes the last
/// millimetre of its approach in about this long at the slowest speeds seen (≈ 2 mm/s).
const CLEARANCE_GRACE_S: f64 = 0.5;
/// A shortened rod is at least this many disk radii long, so that it still blocks the disk.
const MIN_ROD_LENGTH_FACTOR: f64 = 2.0;
/// Disk centres are recorded for the clearance check every this long, s ...
const PATH_STEP_S: f64 = 0.01;
/// ... or, over a look-ahead longer than this many steps (16 min at the step above, beyond
/// every shipped scene), at this many instants spread over it: the path's memory stays bounded
/// (a scene slowed 10⁴-fold asked for gigabytes), and a robot that slow moves micrometres
/// between them.
const PATH_MAX_SLICES: f64 = 100_000.0;

/// The clearance check's recording interval for a look-ahead up to `until_s`, s.
fn path_step_s(until_s: f64) -> f64 {
    PATH_STEP_S.max(until_s / PATH_MAX_SLICES)
}

/// The obstacles of trial `trial` (seed `seed`) of `scenario`, in the scene's order.
pub(super) fn place_obstacles(
    scenario: &Scenario,
    robot: &Robot,
    methods: &[MethodConfig],
    trial: usize,
    seed: u64,
) -> Result<Vec<Obstacle>, RunError> {
    let mut slots: Vec<Option<Obstacle>> = scenario
        .obstacles
        .iter()
        .map(|spec| match spec {
            ObstacleSpec::Explicit(o) => Some(o.clone()),
            ObstacleSpec::Hit { .. } => None,
        })
        .collect();
    let mut hits: Vec<usize> = (0..scenario.obstacles.len())
        .filter(|&i| slots[i].is_none())
        .collect();
    hits.sort_by(|&a, &b| {
        hit_at_s(&scenario.obstacles[a]).total_cmp(&hit_at_s(&scenario.obstacles[b]))
    });

    // The free model on the commanded base: a joint-space trajectory's ψ(t) with the base's
    // d(t), φ(t) (a task-space trajectory's path depends on its feedback: such scenes have no
    // hit obstacles, `scenario/validate/scene.rs`).
    let base_at = |t: f64| scenario.base_path.at(t).0;
    let psi_at = |t: f64| scenario.trajectory.at(t).0;
    let free_path = OnBase {
        base: &base_at,
        psi: &psi_at,
    };
    for (n, &i) in hits.iter().enumerate() {
        let ObstacleSpec::Hit {
            name,
            segment,
            disk,
            at_s,
            shape,
            friction,
            compliance,
        } = &scenario.obstacles[i]
        else {
            unreachable!("hits holds the indices of hit obstacles")
        };
        let seg = &robot.segments[segment - 1];
        let placement_error = |message: String| RunError::Placement {
            scenario: scenario.name.clone(),
            obstacle: name.clone(),
            message,
        };
        let model_obstacle = || match *shape {
            HitShape::Rod { radius_m, length_m } => hit_rod(
                robot, &free_path, *segment, *disk, *at_s, radius_m, length_m, name,
            ),
            HitShape::Wall {
                side_m,
                thickness_m,
            } => hit_wall(
                robot,
                &free_path,
                *segment,
                *disk,
                *at_s,
                side_m,
                thickness_m,
                name,
            ),
        };
        let min_m = MIN_ROD_LENGTH_FACTOR * seg.disk_radius_m;
        let until_s = *at_s - CLEARANCE_GRACE_S;
        let mut placed = if n == 0 {
            match *shape {
                // A rod across the disk's motion at `at_s` can lie across where the robot was
                // earlier (under insertion a disk moves along its own axis, and the disks
                // distal to it pass where the rod is): shortened until the free path clears it.
                HitShape::Rod { radius_m, length_m } => {
                    let path = model_path(robot, &free_path, until_s);
                    let rod_of_length = |l: f64| {
                        hit_rod(robot, &free_path, *segment, *disk, *at_s, radius_m, l, name)
                    };
                    clear_rod(&rod_of_length, length_m, min_m, &path, robot, until_s)
                        .map_err(placement_error)?
                }
                HitShape::Wall { .. } => model_obstacle(),
            }
        } else {
            let so_far: Vec<Obstacle> = slots.iter().flatten().cloned().collect();
            let mut probe = DiskProbe::new(*segment, *disk, *at_s);
            run_trial(
                &Trial {
                    scenario,
                    methods,
                    trial,
                    seed,
                    // A look-ahead is short; the trial it places checks the flag.
                    stop: &super::scenario::NEVER,
                },
                &so_far,
                &mut probe,
                at_s + 2.0 * MOTION_HALF_SPAN_S,
            )?;
            match (probe.pose_and_motion(), *shape) {
                (
                    Some((pose, motion)),
                    HitShape::Wall {
                        side_m,
                        thickness_m,
                    },
                ) => wall_across_motion(
                    &pose,
                    &motion,
                    seg.disk_radius_m,
                    seg.disk_height_m,
                    side_m,
                    thickness_m,
                    name,
                ),
                (Some((pose, motion)), HitShape::Rod { radius_m, length_m }) => {
                    // Across the motion in the disk's plane is undefined only if the disk
                    // moves along its own axis; the disk's x axis is then as good as any.
                    let fallback = pose.rotation * Vec3::x();
                    let rod_of_length = |l: f64| {
                        rod_across_motion(
                            &pose,
                            &motion,
                            &fallback,
                            seg.disk_radius_m,
                            radius_m,
                            l,
                            name,
                        )
                    };
                    // A rod across the disk's motion *now* can lie along where the robot was
                    // earlier, on a path that turns (seen while choosing multi-seg1-seg2's
                    // rods: segment 2's disk 4 rested on a full-length rod from t = 0):
                    // shorten it until nothing came near it before the hit.
                    clear_rod(&rod_of_length, length_m, min_m, &probe.path, robot, until_s)
                        .map_err(placement_error)?
                }
                // The scenario ends before `at_s`: the obstacle is never reached either way.
                (None, _) => model_obstacle(),
            }
        };
        placed.friction = *friction;
        placed.compliance = *compliance;
        slots[i] = Some(placed);
    }
    Ok(slots.into_iter().flatten().collect())
}

/// `rod_of_length(l)` for the longest l of `length_m`, its halves, … (down to `min_m`) that no
/// disk of `path` came near before `until_s`; why not, if even the shortest is touched.
fn clear_rod(
    rod_of_length: &dyn Fn(f64) -> Obstacle,
    length_m: f64,
    min_m: f64,
    path: &[(f64, usize, Vec3)],
    robot: &Robot,
    until_s: f64,
) -> Result<Obstacle, String> {
    let mut l = length_m;
    while l > min_m && touched_before(path, &rod_of_length(l), robot, until_s) {
        l = (0.5 * l).max(min_m);
    }
    let rod = rod_of_length(l);
    if touched_before(path, &rod, robot, until_s) {
        // The robot would start on it or sweep through it: another disk, not the named one,
        // meets it first (a disk moving along its own axis, as under insertion, has its distal
        // disks ahead of it).
        return Err(format!(
            "even a {:.1} mm rod across the disk's motion at the hit lies where the robot \
             passes before {until_s:.2} s; aim at a disk that moves sideways there (not along \
             its own axis, as an inserted segment's do) or give the obstacle's shape explicitly",
            l * 1e3
        ));
    }
    Ok(rod)
}

/// Every disk centre (t, segment, centre in {W}) of the free model along `free_path`, every
/// [`path_step_s`] from 0 to `until_s`: what a look-ahead run's [`DiskProbe`] records, before
/// any contact.
fn model_path(robot: &Robot, free_path: &dyn FreePath, until_s: f64) -> Vec<(f64, usize, Vec3)> {
    let mut path = Vec::new();
    let step_s = path_step_s(until_s);
    let mut i = 0u32;
    loop {
        let t = f64::from(i) * step_s;
        if t >= until_s {
            return path;
        }
        for (s, seg) in robot.segments.iter().enumerate() {
            // Disk 0 of segment k > 1 is segment k − 1's end disk, already recorded.
            for j in usize::from(s > 0)..=seg.disks {
                let centre = disk_on_path(robot, free_path, s + 1, j, t)
                    .translation
                    .vector;
                path.push((t, s + 1, centre));
            }
        }
        i += 1;
    }
}

/// Whether a disk of `path`, taken as a ball of its radius (a disk is thinner: this errs
/// towards a shorter rod), came within `rod` before scenario time `until_s`.
fn touched_before(
    path: &[(f64, usize, Vec3)],
    rod: &Obstacle,
    robot: &Robot,
    until_s: f64,
) -> bool {
    let ObstacleShape::Rod { a_m, b_m, radius_m } = rod.shape else {
        return false;
    };
    path.iter()
        .take_while(|(t, ..)| *t < until_s)
        .any(|(_, k, c)| {
            let ab = b_m - a_m;
            let u = ((c - a_m).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (c - (a_m + ab * u)).norm() < robot.segments[k - 1].disk_radius_m + radius_m
        })
}

fn hit_at_s(spec: &ObstacleSpec) -> f64 {
    match spec {
        ObstacleSpec::Hit { at_s, .. } => *at_s,
        ObstacleSpec::Explicit(_) => f64::NEG_INFINITY,
    }
}

/// Watches one disk's true pose around one instant of a look-ahead run.
struct DiskProbe {
    segment: usize,
    disk: usize,
    at_s: f64,
    /// (t, pose) of the first step at or after at_s − span, the step nearest at_s, and the last
    /// step at or before at_s + span.
    before: Option<(f64, Iso3)>,
    nearest: Option<(f64, Iso3)>,
    after: Option<(f64, Iso3)>,
    /// Every disk centre (t, segment, centre in {W}) every `step_s`.
    path: Vec<(f64, usize, Vec3)>,
    step_s: f64,
}

impl DiskProbe {
    fn new(segment: usize, disk: usize, at_s: f64) -> Self {
        Self {
            segment,
            disk,
            at_s,
            before: None,
            nearest: None,
            after: None,
            path: Vec::new(),
            step_s: path_step_s(at_s + 2.0 * MOTION_HALF_SPAN_S),
        }
    }

    /// The disk's pose at at_s and its displacement across the span (a direction, not scaled).
    fn pose_and_motion(&self) -> Option<(Iso3, Vec3)> {
        let (_, here) = self.nearest?;
        let (t_b, before) = self.before?;
        let (t_a, after) = self.after?;
        (t_a > t_b).then(|| (here, after.translation.vector - before.translation.vector))
    }
}

impl RunObserver for DiskProbe {
    fn physics_step(&mut self, snapshot: &Snapshot) {
        let t = snapshot.t_s;
        if self
            .path
            .last()
            .is_none_or(|(t_last, ..)| t - t_last >= self.step_s - 1e-9)
        {
            for (i, disks) in snapshot.disks.iter().enumerate() {
                // Disk 0 of segment k > 1 is segment k − 1's end disk, already recorded.
                let skip = usize::from(i > 0);
                for d in &disks[skip..] {
                    self.path.push((t, i + 1, d.translation.vector));
                }
            }
        }
        if (t - self.at_s).abs() > MOTION_HALF_SPAN_S + 1e-9 {
            return;
        }
        let Some(pose) = snapshot
            .disks
            .get(self.segment - 1)
            .and_then(|d| d.get(self.disk))
        else {
            return;
        };
        if self.before.is_none() {
            self.before = Some((t, *pose));
        }
        self.after = Some((t, *pose));
        if self
            .nearest
            .is_none_or(|(t_n, _)| (t - self.at_s).abs() < (t_n - self.at_s).abs())
        {
            self.nearest = Some((t, *pose));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod_through(c: Vec3, axis: Vec3) -> Obstacle {
        Obstacle {
            name: "rod".into(),
            shape: ObstacleShape::Rod {
                a_m: c - axis * 0.03,
                b_m: c + axis * 0.03,
                radius_m: 0.003,
            },
            friction: 0.5,
            compliance: None,
        }
    }

    #[test]
    fn the_clearance_path_keeps_its_step_and_bounds_its_length() {
        // Every shipped scene's look-ahead is recorded every 10 ms, as before the bound.
        assert_eq!(path_step_s(60.0), PATH_STEP_S);
        assert_eq!(path_step_s(1000.0), PATH_STEP_S);
        // A scene slowed 10⁴-fold: the instants stay at PATH_MAX_SLICES.
        let until_s = 70_000.0;
        assert!(until_s / path_step_s(until_s) <= PATH_MAX_SLICES + 1e-9);
    }

    #[test]
    fn a_rod_is_touched_before_only_where_a_disk_came_within_its_radius_before_the_instant() {
        let robot = Robot::load(std::path::Path::new("scenes/robots/bajo2012.toml")).unwrap();
        let rim = robot.segments[0].disk_radius_m;
        let mut probe = DiskProbe::new(1, 3, 2.0);
        probe.path.push((0.5, 1, Vec3::new(0.1, 0.0, 0.0)));
        let across = rod_through(Vec3::new(0.1, 0.0, 0.0), Vec3::y());
        assert!(touched_before(&probe.path, &across, &robot, 1.0));
        assert!(
            !touched_before(&probe.path, &across, &robot, 0.5),
            "only before the instant"
        );
        // Just clear of the disk's ball: rim + rod radius away from the axis.
        let clear = rod_through(Vec3::new(0.1 + rim + 0.003 + 1e-4, 0.0, 0.0), Vec3::y());
        assert!(!touched_before(&probe.path, &clear, &robot, 1.0));
        // A short rod whose end stops short of the disk.
        let short = rod_through(Vec3::new(0.1, 0.05, 0.0), Vec3::y());
        assert!(!touched_before(&probe.path, &short, &robot, 1.0));
    }
}
