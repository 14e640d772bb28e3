//! A probe for dense crowds (issue "Dense crowds get through"): the RMP-forest of a 2-D sized
//! built-in (goal RMPa, the collision leaf within a cutoff, a damper; RK4), written again here
//! in f64 from the library's leaf formulas so that directions can be tried on it before they
//! enter the pipelines. Every leaf parameter is a flag, with the **paper's leaves** as the
//! defaults (`--gamma` is the collision leaf's closing weight, `docs/math.md` §3.2.2; `--eps`,
//! `--alpha`, `--eta`, `--wu`, `--wl`, `--cutoff`, `--taper`, `--dt`, `--omega` the frequency
//! bound of §3.2.5). With none it is the built-in's policy with `--paper-leaves` (39 of 250
//! `random-goals` robots home at 40 s, as the CPU backend has it). `--crowd` takes the **crowd
//! leaves'** numbers as the defaults instead (`src/scenario/sized.rs`, the library's own
//! anticipatory gyroscopic force with `--kappa` 10, `--anticipation` 2 s, `--reach` 1.5 m,
//! `--omega` 200, `dt` 0.005: `random-goals` 1,000 has half home at 19.9 s and all at 37.9 s,
//! against the CPU backend's 19.8 and 36.5 with the same `κ`; the crowd leaves have since taken
//! `κ` 30, `--kappa 30`, and the probe keeps 10 so that `docs/scenarios.md`'s table of
//! directions, measured from it, still reproduces). The directions (those not GDS report the work
//! they inject, robot by robot and step by step: math §3.2.6):
//! - `--rhr θ`: a right-hand rule in the goal: while neighbours are sensed ahead (`--sense`),
//!   the goal's direction is turned clockwise by up to `θ` rad (less within `--near-goal`);
//!   `--rhr-speed u` gates the turn by how stuck the robot is, `1 − S(v·ê/u)`;
//! - `--brake c` (with `--crowd`): the pairs the anticipation turns are also damped along
//!   their line, `−c |ψσ| (nᵀṙ) n` on each robot (a GDS damping: it injects nothing);
//! - `--yield r`: the goal does not push into the neighbours it touches: its preferred velocity
//!   `−(β/η) tanh(α|z|) z/|z|` less its part towards each neighbour within `r` (weighted by
//!   `1 − S((ρ − d_S)/(r − d_S))`), its force `η w (v_p − v)` changed accordingly;
//! - `--avo κ`: the gyroscopic force's anticipatory weight (`docs/math.md` §3.2.4; workless,
//!   so it injects nothing), `--avo-horizon T` (2 s), `--avo-reach R` (2 m), `--avo-miss m`
//!   (0.4 m: where the miss factor reaches 0), `--avo-side δ` (0.05 m), `--avo-need g` (in
//!   place of the miss factor, the turn the pair needs to miss by `--avo-miss` before `t*`,
//!   `min(1, g (m − |p|)₊/(|ṙ| t*²))`); `--alone` drops every pair leaf, for the goals' own
//!   arrival times; the goal's gains are `--goal-beta`, `--goal-alpha`, `--goal-eta` (1 each);
//!   `--every s` prints the robots home, their mean speed and speed towards their goals every
//!   `s` seconds;
//! - `--soft k`: a soft personal space, `Φ = ½ k (z_R − z)₊²` on the collision map with
//!   `z_R = R/d_S − 1` (`--soft-range R`, 0.4 m), a conservative pair potential with no metric
//!   of its own (a GDS leaf, so it injects nothing);
//! - `--steer k`: a workless turn of each robot's own velocity away from the side its
//!   neighbours ahead crowd (within `--steer-reach`, 1.5 m), `−k clamp(s, −1, 1) S_cw v_i`
//!   (see `Probe::steer`; it does no work); `--steer-unclamped`, `s` a plain sum over
//!   neighbours;
//! - `--align k`: like-minded neighbours move together, a pair damping `−k c τ (v_i − v_j)` on
//!   robot `i` (its negative on `j`) over the neighbours within `--align-reach` (1 m), `c =
//!   max(0, ê_iᵀê_j)` the agreement of their directions to their goals, `τ` the nearness of
//!   `Probe::near` (a GDS damping on `x_i − x_j`: the pair's power `−k c τ |v_i − v_j|² ≤ 0`);
//! - `--orca r`: ORCA's velocity (`dodgy_2d`, radius `r`, horizon `--horizon`) as the target of
//!   a tracking leaf, metric `c I` (`--c`), force `k c (v_ORCA − v)` (`--k`).
//!
//! ```text
//! cargo run --release --example crowd_probe -- random-goals --robots 250 --duration 40
//! cargo run --release --example crowd_probe -- circle-swap --robots 250 --duration 60 --gamma 0.001 --wl 1 --cutoff 0.5 --taper 0.15
//! ```
//! (A flag given twice takes its first value.)

#[path = "common/orca.rs"]
mod common;

use common::Orca;
use nalgebra::{Matrix2, Vector2};
use rayon::prelude::*;
use swarm_rmp::leaves::{Anticipation, Collision, Damper, GoalA, Taper};
use swarm_rmp::neighbours::{NeighbourLists, NeighbourSearch};
use swarm_rmp::sim::GOAL_REACHED;
use swarm_rmp::taskmap::PairGeometry;
use swarm_rmp::{Goal, Scenario};

type V = Vector2<f64>;

struct Probe {
    goal: GoalA,
    damper: Damper,
    collision: Collision,
    safety: f64,
    cutoff: f64,
    goals: Vec<V>,
    /// Right-hand rule: the largest turn, the sensing radius and the sensed count that
    /// saturates it.
    rhr: Option<Rhr>,
    /// ORCA tracking: metric `c I`, force `k c (v_ORCA − v)`.
    track: Option<Track>,
    /// A workless gyroscopic pair force `κ τ(ρ) S_cw (v_i − v_j)` on robot `i` (and its
    /// negative on `j`): `κ`, where `τ` is the collision taper.
    gyro: f64,
    gyro_closing: bool,
    gyro_reach: Option<f64>,
    /// An anticipatory 1-D GDS added to the collision leaf on the same `z`:
    /// `G = c τ_R(ρ) min(0, ż)²/z²` (the inverse time to contact, squared), `B = η_a G`, `Φ = 0`.
    ttc: Option<Ttc>,
    /// A workless anticipatory turn of pairs on a collision course (`--avo κ`).
    avo: Option<Avo>,
    /// `--brake c`: the anticipation's pairs damped along their line (see `robot`).
    brake: f64,
    /// `--yield r`: the goal does not push into neighbours within `r` (see `robot`).
    yielding: Option<f64>,
    /// `--crowd`: the library's anticipatory gyroscopic force (`κ`, `T`, `R`; §3.2.4).
    anticipation: Option<(f64, Anticipation)>,
    /// `--soft k --soft-range R`: a soft personal space, `Φ = ½ k (z_R − z)₊²` on the collision
    /// map (`z_R = R/d_S − 1`), no metric of its own (a conservative pair potential: GDS).
    soft: Option<(f64, f64)>,
    /// `--steer k --steer-reach R`: a workless turn of each robot's own velocity away from
    /// the side its neighbours ahead crowd, `−k clamp(s, −1, 1) S_cw v_i` with
    /// `s = (S_cw v̂_i)ᵀ Σ_j τ(ρ) max(0, v̂_iᵀ r̂) r̂`, `r = x_j − x_i`, `τ` falling smoothly from
    /// 1 at `d_S` to 0 at `R` (`v_iᵀ S_cw v_i = 0`: it does no work).
    steer: Option<(f64, f64)>,
    /// `--steer-unclamped`: the turn's `s` not clamped, a sum of one term per neighbour (as a
    /// pair leaf would give it).
    steer_unclamped: bool,
    /// `--align k --align-reach R`: like-minded neighbours damped towards each other's velocity
    /// (see `robot`).
    align: Option<(f64, f64)>,
    /// `--alone`: no pair leaves (each robot as if alone: the goal's own arrival times).
    alone: bool,
    /// How far pairs are looked at: the largest of the cutoff and the anticipatory reach.
    reach: f64,
}

/// A workless force `κ ψ σ A ṙ` on robot `i` (its negative on `j`) for pairs on a collision
/// course: `ψ` is 1 while the predicted closest approach `|p|`, `p = r + t* ṙ`,
/// `t* = −rᵀṙ/|ṙ|²`, is under `miss` and `t*` under `horizon/2`, fading smoothly to 0 at
/// `|p| = miss + width`... (see `weight`); `σ ∈ [−1, 1]` the side that widens the miss, +1
/// (clockwise, keep right) when head-on. Any scalar weight of the pair's state keeps
/// `ṙᵀ A ṙ = 0`: the force does no work.
#[derive(Clone, Copy)]
struct Avo {
    kappa: f64,
    reach: f64,
    horizon: f64,
    miss: f64,
    side: f64,
    /// `--avo-need g`: in place of the miss factor, the turn the pair needs,
    /// `min(1, g (miss − |p|)₊ / (|ṙ| t*²))`.
    need: Option<f64>,
}

impl Avo {
    /// `ψ σ` for the pair at `r = x_i − x_j`, `ṙ = v_i − v_j`, at distance `rho`.
    fn weight(&self, r: V, rd: V, rho: f64, safety: f64) -> f64 {
        let speed2 = rd.norm_squared();
        let closing = -r.dot(&rd);
        if closing <= 0.0 || speed2 == 0.0 || rho >= self.reach {
            return 0.0;
        }
        let t = closing / speed2;
        let p = r + rd * t;
        let miss = p.norm();
        let f_time = smooth((t / 0.1).min(1.0))
            * (1.0 - smooth(((t - self.horizon / 2.0) / (self.horizon / 2.0)).clamp(0.0, 1.0)));
        let f_miss = match self.need {
            Some(gain) => (gain * (self.miss - miss).max(0.0) / (speed2.sqrt() * t * t)).min(1.0),
            None => 1.0 - smooth(((miss - safety) / (self.miss - safety)).clamp(0.0, 1.0)),
        };
        let f_reach = 1.0 - smooth(((rho - self.reach / 2.0) / (self.reach / 2.0)).clamp(0.0, 1.0));
        let turned = V::new(rd[1], -rd[0]);
        let q = turned.dot(&p) / speed2.sqrt();
        let side = (q / self.side + 1.0).clamp(-1.0, 1.0);
        self.kappa * f_time * f_miss * f_reach * side
    }
}

#[derive(Clone, Copy)]
struct Ttc {
    c: f64,
    reach: f64,
    eta: f64,
}

impl Ttc {
    /// The anticipatory terms at `(z, ż)` for a pair at `ρ`, in the collision map `z = ρ/s − 1`.
    fn terms(&self, z: f64, zd: f64, safety: f64) -> swarm_rmp::leaves::ScalarTerms {
        let taper = Taper::new(self.reach, self.reach / 2.0, safety);
        let (tau, dtau) = taper.factor(z);
        let z = z.max(swarm_rmp::leaves::COLLISION_Z_MIN);
        let m = zd.min(0.0);
        let g = self.c * tau * m * m / (z * z);
        swarm_rmp::leaves::ScalarTerms {
            g,
            dg_dz: self.c * m * m * (dtau / (z * z) - 2.0 * tau / (z * z * z)),
            dg_dzd: 2.0 * self.c * tau * m / (z * z),
            dphi: 0.0,
            b: self.eta * g,
            phi: 0.0,
        }
    }
}

#[derive(Clone, Copy)]
struct Track {
    radius: f64,
    k: f64,
    c: f64,
    horizon: f64,
}

#[derive(Clone, Copy)]
struct Rhr {
    turn: f64,
    sense: f64,
    near_goal: f64,
    /// `--rhr-speed u`: the turn is gated by how stuck the robot is, `1 − S(v·ê/u)` (1 at or
    /// below no progress towards its goal, 0 from `u` on).
    speed: Option<f64>,
}

fn rotate(z: V, angle: f64) -> V {
    let (s, c) = angle.sin_cos();
    V::new(c * z[0] - s * z[1], s * z[0] + c * z[1])
}

impl Probe {
    /// Robot `i`'s neighbours within `reach` (and not on top of it): each one's index, offset
    /// `r = x_j − x_i`, its distance `ρ`, and its nearness `1 − S((ρ − d_S)/(reach − d_S))`,
    /// 1 at `d_S` and falling smoothly to 0 at `reach`.
    fn near<'a>(
        &'a self,
        i: usize,
        x: &'a [V],
        lists: &'a NeighbourLists,
        reach: f64,
    ) -> impl Iterator<Item = (usize, V, f64, f64)> + 'a {
        let xi = x[i];
        lists.of(i).iter().filter_map(move |&j| {
            let r = x[j as usize] - xi;
            let rho = r.norm();
            (rho < reach && rho > 1e-9).then(|| {
                (j as usize, r, rho, 1.0 - smooth(((rho - self.safety) / (reach - self.safety)).clamp(0.0, 1.0)))
            })
        })
    }

    /// `(a_i, p_i)`: the forest's acceleration of robot `i` and the power the mechanism's
    /// extra force does on it.
    fn robot(&self, i: usize, x: &[V], v: &[V], lists: &NeighbourLists, target: &[V]) -> (V, f64) {
        let (xi, vi) = (x[i], v[i]);
        let mut f = V::zeros();
        let mut m = Matrix2::zeros();
        // Goal RMPa at the (possibly turned) target.
        let z = xi - self.goals[i];
        let (fg, w) = self.goal.force_in(&z, &vi);
        let mut power = 0.0;
        let mut fgoal = fg;
        if let Some(rhr) = self.rhr {
            let to_goal = -z;
            let dist = to_goal.norm();
            if dist > 1e-9 {
                let e = to_goal / dist;
                let mut sensed = 0.0;
                for (_, r, rho, near) in self.near(i, x, lists, rhr.sense) {
                    sensed += (e.dot(&r) / rho).max(0.0) * near;
                }
                let stuck = rhr.speed.map_or(1.0, |u| 1.0 - smooth((vi.dot(&e) / u).clamp(0.0, 1.0)));
                let angle = -rhr.turn * stuck * sensed.min(1.0) * (dist / rhr.near_goal).min(1.0);
                let turned = rotate(z, angle);
                let (ft, _) = self.goal.force_in(&turned, &vi);
                power = vi.dot(&(ft - fg));
                fgoal = ft;
            }
        }
        if let Some(reach) = self.yielding {
            // The goal's preferred velocity `v_p = −(β/η) tanh(α|z|) z/|z|` (its force is
            // `η w (v_p − v) − ξ`), less its parts towards the neighbours close ahead, each
            // weighted by `1 − S((ρ − d_S)/(reach − d_S))`: a robot does not push into a
            // neighbour it touches.
            let preferred = -self.goal.potential_gradient_in(&z) / (self.goal.eta * w);
            let mut yielded = preferred;
            for (_, r, rho, near) in self.near(i, x, lists, reach) {
                let toward = r / rho;
                yielded -= toward * (near * yielded.dot(&toward).max(0.0));
            }
            let change = (yielded - preferred) * (self.goal.eta * w);
            power += vi.dot(&change);
            fgoal += change;
        }
        f += fgoal;
        m += Matrix2::identity() * w;
        if let Some(track) = self.track {
            f += (target[i] - vi) * (track.k * track.c);
            m += Matrix2::identity() * track.c;
            power += vi.dot(&target[i]) * (track.k * track.c);
        }
        f += self.damper.force_in(&vi);
        m += Matrix2::identity() * self.damper.c;
        if let Some((k, reach)) = self.steer {
            let speed = vi.norm();
            if speed > 1e-9 {
                let ahead = vi / speed;
                let mut crowd = V::zeros();
                for (_, r, rho, near) in self.near(i, x, lists, reach) {
                    let r = r / rho;
                    crowd += r * (near * ahead.dot(&r).max(0.0));
                }
                let cw = V::new(vi[1], -vi[0]);
                let s = (cw / speed).dot(&crowd);
                let s = if self.steer_unclamped { s } else { s.clamp(-1.0, 1.0) };
                f -= cw * (k * s);
            }
        }
        if let Some((k, reach)) = self.align {
            // A pair damping `−k c τ (v_i − v_j)`, symmetric in the pair (`c` and `τ` are), so
            // the pair's power is `−k c τ |v_i − v_j|² ≤ 0`: it only dissipates.
            let own = (self.goals[i] - xi).try_normalize(1e-9);
            for (j, _, _, near) in self.near(i, x, lists, reach) {
                let other = (self.goals[j] - x[j]).try_normalize(1e-9);
                if let (Some(a), Some(b)) = (own, other) {
                    f -= (vi - v[j]) * (k * a.dot(&b).max(0.0) * near);
                }
            }
        }
        for &j in lists.of(i).iter().filter(|_| !self.alone) {
            let j = j as usize;
            let g = PairGeometry::new(xi - x[j], vi - v[j], self.safety, 1.0);
            if g.rho >= self.reach {
                continue;
            }
            let (zd_own, curvature) = (g.own_rate(&vi), g.own_curvature(&vi));
            let mut terms = if g.rho < self.cutoff {
                self.collision.terms_in(g.z, zd_own)
            } else {
                swarm_rmp::leaves::ScalarTerms { g: 0.0, dg_dz: 0.0, dg_dzd: 0.0, dphi: 0.0, b: 0.0, phi: 0.0 }
            };
            if let Some(ttc) = self.ttc {
                let a = ttc.terms(g.z, zd_own, self.safety);
                terms.g += a.g;
                terms.dg_dz += a.dg_dz;
                terms.dg_dzd += a.dg_dzd;
                terms.b += a.b;
            }
            if let Some((k, z_r)) = self.soft {
                let over = (z_r - g.z).max(0.0);
                terms.dphi -= k * over;
                terms.phi += 0.5 * k * over * over;
            }
            if let Some(avo) = self.avo {
                let w = avo.weight(g.n * g.rho, g.rd, g.rho, self.safety);
                f += V::new(g.rd[1], -g.rd[0]) * w;
            }
            if let Some((kappa, anticipation)) = self.anticipation {
                let weight = anticipation.weight(&g);
                f += V::new(g.rd[1], -g.rd[0]) * (kappa * weight);
                // `--brake c`: the pairs the anticipation turns are also damped along `n`,
                // `−c |ψσ| (nᵀṙ) n` (a damping: the pair's power `−c |ψσ| (nᵀṙ)² ≤ 0`).
                if self.brake > 0.0 {
                    f -= g.n * (self.brake * weight.abs() * g.n.dot(&g.rd));
                }
            }
            let (fs, ms) = terms.force_and_metric(zd_own, g.zd);
            let s = g.scale;
            f += g.n * ((fs - ms * curvature) / s);
            m += g.n * g.n.transpose() * (ms / (s * s));
            if self.gyro != 0.0 {
                let tau = match self.gyro_reach {
                    Some(r) => Taper::new(r, r / 2.0, self.safety).factor(g.z).0,
                    None => self.collision.taper.map_or(1.0, |t| t.factor(g.z).0),
                };
                // Clockwise: a pair closing head-on is turned so that each passes on its right.
                // With `--gyro-closing`, weighted by the cosine of approach, max(0, −nᵀṙ)/|ṙ|.
                let speed = g.rd.norm();
                let closing = if self.gyro_closing {
                    if speed > 0.0 {
                        (-g.n.dot(&g.rd)).max(0.0) / speed
                    } else {
                        0.0
                    }
                } else {
                    1.0
                };
                f += V::new(g.rd[1], -g.rd[0]) * (self.gyro * tau * closing);
            }
        }
        (m.try_inverse().map_or(V::repeat(f64::NAN), |mi| mi * f), power)
    }

    fn accelerations(&self, x: &[V], v: &[V], lists: &NeighbourLists, target: &[V]) -> Vec<(V, f64)> {
        (0..x.len()).into_par_iter().map(|i| self.robot(i, x, v, lists, target)).collect()
    }

    /// ORCA's velocity for every robot at `(x, v)` (RVO2's settings as in `examples/orca.rs`).
    fn orca(&self, track: &Track, x: &[V], v: &[V], lists: &NeighbourLists, dt: f64, step: usize) -> Vec<V> {
        let orca = Orca { radius: track.radius, max_speed: 1.0, neighbours: 16, range: 1.5, horizon: track.horizon };
        let flat = |p: &[V]| p.iter().map(|q| [q[0], q[1]]).collect::<Vec<_>>();
        let next = orca.velocities(&flat(x), &flat(v), &flat(&self.goals), lists, dt, step);
        next.into_iter().map(|p| V::new(p[0], p[1])).collect()
    }
}

fn smooth(t: f64) -> f64 {
    t * t * t * (t * (6.0 * t - 15.0) + 10.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let crowd = args.iter().any(|a| a == "--crowd");
    let num = |flag: &str, default: f64| value(flag).map(|s| s.parse::<f64>().expect("a number")).unwrap_or(default);
    // `--crowd`: the crowd leaves' defaults (`src/scenario/sized.rs`) in place of the paper's.
    let pick = |paper: f64, crowd_leaves: f64| if crowd { crowd_leaves } else { paper };
    let name = args.first().cloned().unwrap_or_else(|| "circle-swap".into());
    let robots = value("--robots").map(|s| s.parse()).transpose()?;
    let seed = value("--seed").map(|s| s.parse()).transpose()?;
    let scenario = Scenario::find_sized(&name, &swarm_rmp::scenario::Size::of(robots, seed))?;
    let duration = num("--duration", scenario.duration);
    let n = scenario.robots();
    let mut goals = vec![V::zeros(); n];
    for (robot, goal) in scenario.goals() {
        let Goal::Fixed(g) = goal else { return Err("moving goal".into()) };
        goals[robot] = V::new(g[0], g[1]);
    }
    let safety = 0.18;
    let cutoff = num("--cutoff", pick(1.0, 0.5));
    let taper = num("--taper", pick(0.25, 0.15));
    let w_u = num("--wu", 10.0);
    let w_l = num("--wl", pick(0.01, 10.0));
    let rhr = value("--rhr").map(|s| Rhr {
        turn: s.parse().expect("an angle"),
        sense: num("--sense", 1.0),
        near_goal: num("--near-goal", 1.0),
        speed: value("--rhr-speed").map(|s| s.parse().expect("m/s")),
    });
    let anticipation = crowd.then(|| {
        (num("--kappa", 10.0), Anticipation { horizon: num("--anticipation", 2.0), reach: num("--reach", 1.5) })
    });
    let probe = Probe {
        goal: GoalA {
            dim: 2,
            w_u,
            w_l,
            sigma: 0.1,
            beta: num("--goal-beta", pick(1.0, 4.0)),
            alpha: num("--goal-alpha", 1.0),
            eta: num("--goal-eta", pick(1.0, 4.0)),
        },
        damper: Damper { dim: 2, c: 0.01, eta: 0.01 },
        collision: Collision {
            taper: Some(Taper::new(cutoff, taper, safety)),
            closing: num("--gamma", pick(1.0, 1e-3)),
            frequency_bound: value("--omega").map(|s| s.parse().expect("rad/s")).or(crowd.then_some(200.0)),
            ..Collision::new(num("--alpha", 1e-5), num("--eps", pick(1e-5, 1e-3)), num("--eta", 0.2))
        },
        safety,
        cutoff,
        goals,
        rhr,
        gyro: num("--gyro", 0.0),
        gyro_closing: args.iter().any(|a| a == "--gyro-closing"),
        gyro_reach: value("--gyro-reach").map(|s| s.parse().expect("metres")),
        track: value("--orca").map(|s| Track {
            radius: s.parse().expect("a radius"),
            k: num("--k", 5.0),
            c: num("--c", 1.0),
            horizon: num("--horizon", 2.0),
        }),
        ttc: value("--ttc").map(|s| Ttc {
            c: s.parse().expect("a weight"),
            reach: num("--ttc-reach", 1.5),
            eta: num("--ttc-eta", 1.0),
        }),
        alone: args.iter().any(|a| a == "--alone"),
        align: value("--align").map(|s| (s.parse().expect("a gain"), num("--align-reach", 1.0))),
        steer_unclamped: args.iter().any(|a| a == "--steer-unclamped"),
        steer: value("--steer").map(|s| (s.parse().expect("a gain"), num("--steer-reach", 1.5))),
        soft: value("--soft").map(|s| (s.parse().expect("a stiffness"), num("--soft-range", 0.4) / safety - 1.0)),
        anticipation,
        brake: num("--brake", 0.0),
        yielding: value("--yield").map(|s| s.parse().expect("metres")),
        avo: value("--avo").map(|s| Avo {
            kappa: s.parse().expect("a weight"),
            reach: num("--avo-reach", 2.0),
            horizon: num("--avo-horizon", 2.0),
            miss: num("--avo-miss", 0.4),
            side: num("--avo-side", 0.05),
            need: value("--avo-need").map(|s| s.parse().expect("a gain")),
        }),
        reach: cutoff
            .max(value("--avo").map_or(0.0, |_| num("--avo-reach", 2.0)))
            .max(value("--ttc").map_or(0.0, |_| num("--ttc-reach", 1.5)))
            .max(num("--gyro-reach", 0.0))
            .max(anticipation.map_or(0.0, |(_, a)| a.reach))
            .max(value("--soft").map_or(0.0, |_| num("--soft-range", 0.4)))
            .max(value("--steer").map_or(0.0, |_| num("--steer-reach", 1.5)))
            .max(value("--align").map_or(0.0, |_| num("--align-reach", 1.0))),
    };
    let dt = num("--dt", pick(0.01, 0.005));
    let every = value("--every").map(|s| (s.parse::<f64>().expect("seconds") / dt).round() as usize);
    let steps = (duration / dt).round() as usize;
    let mut x: Vec<V> = scenario.positions.as_slice().chunks_exact(2).map(|c| V::new(c[0], c[1])).collect();
    let mut v = vec![V::zeros(); n];
    let range = probe.reach.max(rhr.map_or(0.0, |r| r.sense)).max(if probe.track.is_some() { 1.5 } else { 0.0 });
    let mut search = NeighbourSearch::new(range + 0.1);
    let mut lists = NeighbourLists::default();
    let (mut closest, mut injected, mut absorbed) = (f64::INFINITY, 0.0, 0.0);
    let mut all_home = None;
    let mut half_home = None;
    let home = |x: &[V]| x.iter().zip(&probe.goals).filter(|(p, g)| (*p - *g).norm() <= GOAL_REACHED).count();
    for step in 0..steps {
        search.search(&x, &mut lists);
        let target = match &probe.track {
            Some(track) => probe.orca(track, &x, &v, &lists, dt, step),
            None => Vec::new(),
        };
        let k1 = probe.accelerations(&x, &v, &lists, &target);
        let shift = |h: f64, dx: &[V], dv: &[(V, f64)]| -> (Vec<V>, Vec<V>) {
            (x.iter().zip(dx).map(|(a, b)| a + b * h).collect(), v.iter().zip(dv).map(|(a, b)| a + b.0 * h).collect())
        };
        let (x2, v2) = shift(dt / 2.0, &v, &k1);
        let k2 = probe.accelerations(&x2, &v2, &lists, &target);
        let (x3, v3) = shift(dt / 2.0, &v2, &k2);
        let k3 = probe.accelerations(&x3, &v3, &lists, &target);
        let (x4, v4) = shift(dt, &v3, &k3);
        let k4 = probe.accelerations(&x4, &v4, &lists, &target);
        for i in 0..n {
            let p = (k1[i].1 + 2.0 * k2[i].1 + 2.0 * k3[i].1 + k4[i].1) / 6.0 * dt;
            if p > 0.0 {
                injected += p
            } else {
                absorbed -= p
            }
            x[i] += (v[i] + v2[i] * 2.0 + v3[i] * 2.0 + v4[i]) * (dt / 6.0);
            v[i] += (k1[i].0 + k2[i].0 * 2.0 + k3[i].0 * 2.0 + k4[i].0) * (dt / 6.0);
        }
        for [i, j] in lists.pairs() {
            closest = closest.min((x[i] - x[j]).norm());
        }
        if !x.iter().all(|p| p.iter().all(|c| c.is_finite())) {
            return Err(format!("diverged at step {step}").into());
        }
        let t = (step + 1) as f64 * dt;
        if half_home.is_none() && 2 * home(&x) >= n {
            half_home = Some(t);
        }
        if all_home.is_none() && home(&x) == n {
            all_home = Some(t);
        }
        if (step + 1) % every.unwrap_or((steps / 10).max(1)) == 0 {
            let away: Vec<usize> = (0..n).filter(|&i| (x[i] - probe.goals[i]).norm() > GOAL_REACHED).collect();
            let count = away.len().max(1) as f64;
            let speed = away.iter().map(|&i| v[i].norm()).sum::<f64>() / count;
            let toward = away.iter().map(|&i| v[i].dot(&(probe.goals[i] - x[i]).normalize())).sum::<f64>() / count;
            eprintln!("t {t:6.2}  home {:5}  closest {closest:.4}  speed {speed:.3}  toward {toward:.3}", home(&x));
        }
    }
    let dist: Vec<f64> = x.iter().zip(&probe.goals).map(|(p, g)| (p - g).norm()).collect();
    let mut sorted = dist.clone();
    sorted.sort_by(f64::total_cmp);
    println!(
        "{name} {n}: home {}/{n} at {duration} s, half home {}, all home {}, closest {closest:.4} m, median distance {:.3} m, injected {injected:.4} J, absorbed {absorbed:.4} J",
        home(&x),
        half_home.map_or("never".to_string(), |t| format!("{t:.2} s")),
        all_home.map_or("never".to_string(), |t| format!("{t:.2} s")),
        sorted[n / 2]
    );
    Ok(())
}
