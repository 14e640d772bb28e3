//! Every leaf's closed-form `M` and `f` against the general GDS formula of SPEC §2, with `G`
//! differentiated numerically, and its `∇Φ` against differences of `Φ`.

mod common;

use common::{gradient, jacobian, rel_err, Rng};
use nalgebra::{DMatrix, DVector};
use swarm_rmp::leaves::{
    Anticipation, Collision, Damper, DistanceA, DistanceB, Energy, GoalA, GoalB, Leaf, ScalarGds, Taper,
};
use swarm_rmp::taskmap::PairGeometry;

const H: f64 = 1e-6;
/// Central differences of smooth `G` and `Φ` with h = 1e-6 err by ~1e-10 relative; the
/// collision metric `z⁻⁴` near z = 0.05 has large derivatives, so 1e-6 relative keeps margin.
const TOL: f64 = 1e-6;

/// SPEC §2: `M = G + Ξ`, `Ξ = ½ Σ_i ż_i ∂_ż g_i`;
/// `f = −∇Φ − B ż − ξ`, `ξ = [∂_z g_i ż]_i ż − ½ ∇_z(żᵀ G ż)`.
fn gds_rmp(leaf: &dyn Leaf, z: &DVector<f64>, zd: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let m = z.len();
    let g = leaf.metric(z, zd);
    let mut xi_big = DMatrix::zeros(m, m);
    let mut curv = DMatrix::zeros(m, m);
    for i in 0..m {
        // ∂_ż g_i and ∂_z g_i: Jacobians of column i of G.
        let dg_dzd = jacobian(|v| leaf.metric(z, v).column(i).into_owned(), zd, H);
        let dg_dz = jacobian(|y| leaf.metric(y, zd).column(i).into_owned(), z, H);
        xi_big += dg_dzd * (0.5 * zd[i]);
        curv.set_column(i, &(dg_dz * zd));
    }
    let energy_gradient = gradient(|y| zd.dot(&(leaf.metric(y, zd) * zd)), z, H);
    let xi = curv * zd - energy_gradient * 0.5;
    let grad_phi = gradient(|y| leaf.potential(y), z, H);
    let f = -grad_phi - leaf.damping(z, zd) * zd - xi;
    (f, g + xi_big)
}

fn check(name: &str, leaf: &dyn Leaf, z: &DVector<f64>, zd: &DVector<f64>) {
    let rmp = leaf.rmp(z, zd);
    let (f, m) = gds_rmp(leaf, z, zd);
    let e = rel_err(rmp.m.as_slice(), m.as_slice());
    assert!(e < TOL, "{name}: M off by {e} at z = {z}, ż = {zd}");
    let e = rel_err(rmp.f.as_slice(), f.as_slice());
    assert!(e < TOL, "{name}: f off by {e} at z = {z}, ż = {zd}");
    let g = gradient(|y| leaf.potential(y), z, H);
    let e = rel_err(leaf.potential_gradient(z).as_slice(), g.as_slice());
    assert!(e < TOL, "{name}: ∇Φ off by {e} at z = {z}");
}

/// [`check`] of a collision leaf at `count` random states: `z` uniform in `[lo, hi)` (above
/// the floor of `z`) and `|ż|` in `[0.01, 2)` of either sign (away from `ż = 0`, where
/// `min(0, ż)` has a kink).
fn check_collision(name: &str, leaf: &Collision, rng: &mut Rng, (lo, hi): (f64, f64), count: usize) {
    for _ in 0..count {
        let z = DVector::from_element(1, rng.range(lo, hi));
        let zd = rng.range(0.01, 2.0) * if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        check(name, leaf, &z, &DVector::from_element(1, zd));
    }
}

#[test]
fn collision_leaf_is_its_gds() {
    check_collision("collision", &Collision::new(1e-5, 1e-8, 0.5), &mut Rng::new(3), (0.05, 2.0), 200);
}

/// A tapered collision leaf as a scenario would give it: d_S = 0.18, cutoff 1 m, taper 0.25 m,
/// so `z` runs from 0 to the taper's start at 3.17 and to the cutoff at 4.56.
fn tapered() -> Collision {
    Collision { taper: Some(Taper::new(1.0, 0.25, 0.18)), ..Collision::new(1e-5, 1e-8, 0.5) }
}

#[test]
fn tapered_collision_leaf_is_its_gds() {
    // SPEC §3.2.1: with w̃ = w τ every formula of §3.2 still comes from one GDS, across the
    // untapered part, the taper and its two ends (the same 1e-6 as the untapered leaf).
    let leaf = tapered();
    let end = leaf.taper.unwrap().end;
    check_collision("tapered collision", &leaf, &mut Rng::new(31), (0.05, end - 1e-3), 300);
}

#[test]
fn collision_leaf_with_a_closing_weight_is_its_gds() {
    // §3.2.2: u = ε + γ min(0, ż) ż is still one GDS's metric, for γ from 0 (a metric that
    // ignores the rate) to above 1, tapered and not (the same 1e-6 as the paper's leaf).
    let mut rng = Rng::new(37);
    for closing in [0.0, 1e-3, 0.3, 2.0] {
        for leaf in [Collision { closing, ..Collision::new(1e-5, 1e-8, 0.5) }, Collision { closing, ..tapered() }] {
            let end = leaf.taper.map_or(20.0, |t| t.end);
            check_collision("collision with a closing weight", &leaf, &mut rng, (0.05, end - 1e-3), 100);
        }
    }
}

#[test]
fn a_closing_weight_scales_the_metric_rate_term_alone() {
    // Hand-derived: at z = 1 (w = 1), ż = −2, ε = 1e-8, γ = 0.25: G = ε + γ ż² = 1 + 1e-8,
    // ∂G/∂ż = 2 γ ż = −1, and the potential's slope α w w' = −4α does not change; γ = 1 is
    // the paper's leaf bit for bit.
    let leaf = Collision { closing: 0.25, ..Collision::new(1e-5, 1e-8, 0.5) };
    let t = leaf.terms_in(1.0f64, -2.0);
    assert!((t.g - (1.0 + 1e-8)).abs() < 1e-15, "G = {}", t.g);
    assert!((t.dg_dzd + 1.0).abs() < 1e-15, "∂G/∂ż = {}", t.dg_dzd);
    assert!((t.dphi + 4e-5).abs() < 1e-18, "Φ' = {}", t.dphi);
    let paper = Collision::new(1e-5, 1e-8, 0.5);
    assert_eq!(Collision { closing: 1.0, ..paper }.terms_in(0.7f64, -1.3), paper.terms_in(0.7f64, -1.3));
}

/// The crowd leaves' collision (`α` 1e-5, `ε` 1e-3, `γ` 1e-3, `d_S` 0.18, a 0.5 m cutoff with
/// a 0.15 m taper) under a frequency bound `Ω`.
fn bounded(omega: f64) -> Collision {
    let leaf = Collision::new(1e-5, 1e-3, 0.2);
    Collision { closing: 1e-3, taper: Some(Taper::new(0.5, 0.15, 0.18)), frequency_bound: Some(omega), ..leaf }
}

#[test]
fn collision_leaf_with_a_frequency_bound_is_its_gds() {
    // §3.2.5: u = ε (1 + z_Ω⁶ z⁻⁶) + γ min(0, ż) ż is still one GDS's metric, with the knee
    // z_Ω above (Ω 30: 0.31), inside (100: 0.20) and below (1000: 0.095) the sampled z, and
    // on the paper's untapered leaf (ε 1e-8, Ω 100: z_Ω 1.39); the same 1e-6 as the others.
    let mut rng = Rng::new(41);
    let paper = Collision { frequency_bound: Some(100.0), ..Collision::new(1e-5, 1e-8, 0.5) };
    for leaf in [bounded(30.0), bounded(100.0), bounded(1000.0), paper] {
        let end = leaf.taper.map_or(5.0, |t| t.end);
        check_collision("collision with a frequency bound", &leaf, &mut rng, (0.08, end - 1e-3), 100);
    }
}

#[test]
fn a_frequency_bound_doubles_the_metric_floor_at_its_knee() {
    // Hand-derived: α 1e-5, ε 1e-3 and Ω = √46.08 put the knee at z_Ω = 1/2 (z_Ω⁶ = 72 α/(ε Ω²)
    // = 1/64). There, at rest, w = 16 and w' = −128: G = w · 2ε = 0.032, ∂G/∂z = w' · 2ε +
    // w · (−6ε/z_Ω) = −0.256 − 0.192 = −0.448, and Φ' = α w w' = −0.02048 as without the bound.
    let leaf = Collision { frequency_bound: Some(46.08f64.sqrt()), ..Collision::new(1e-5, 1e-3, 0.5) };
    assert!((leaf.knee6() - 1.0 / 64.0).abs() < 1e-16, "z_Ω⁶ = {}", leaf.knee6());
    let t = leaf.terms_in(0.5f64, 0.0);
    assert!((t.g - 0.032).abs() < 1e-15, "G = {}", t.g);
    assert!((t.dg_dz + 0.448).abs() < 1e-14, "∂G/∂z = {}", t.dg_dz);
    assert!((t.dphi + 0.02048).abs() < 1e-16, "Φ' = {}", t.dphi);
    assert!((t.b - 0.5 * 0.032).abs() < 1e-15, "B = {}", t.b);
    // Without the key the leaf is the old one, bit for bit.
    let old = Collision::new(1e-5, 1e-3, 0.5);
    assert_eq!(Collision { frequency_bound: None, ..old }.terms_in(0.3f64, -0.7), old.terms_in(0.3f64, -0.7));
}

/// `Φ''(z)` by central differences of the leaf's `Φ'`, step `10⁻⁵ z` (relative error ~1e-9 for
/// the `z⁻¹⁰` of the barrier).
fn stiffness(leaf: &Collision, z: f64) -> f64 {
    let h = 1e-5 * z;
    (leaf.terms_in(z + h, 0.0).dphi - leaf.terms_in(z - h, 0.0).dphi) / (2.0 * h)
}

#[test]
fn a_frequency_bound_holds_each_pairs_stiffness_over_its_inertia_under_half_its_square() {
    // §3.2.5: a pair's barrier stiffness over its metric at rest, Φ''/G = 36 α/(ε (z⁶ + z_Ω⁶)),
    // stays under Ω²/2 at every z from the floor to the cutoff, and comes within 1 % of it
    // near the floor; without the bound the same ratio passes Ω²/2 at ρ = 0.2 m (z 1/9).
    for omega in [100.0, 200.0, 400.0] {
        let leaf = bounded(omega);
        let end = leaf.taper.unwrap().end;
        let ratio = |leaf: &Collision, z: f64| stiffness(leaf, z) / leaf.terms_in(z, 0.0).g;
        let mut worst: f64 = 0.0;
        for k in 0..=2000 {
            // Geometric in z from just above the floor (0.01) to just inside the cutoff.
            let z = 0.0101 * ((end - 1e-3) / 0.0101).powf(k as f64 / 2000.0);
            worst = worst.max(ratio(&leaf, z));
        }
        let half = 0.5 * omega * omega;
        assert!(worst <= half * (1.0 + 1e-6), "Ω {omega}: Φ''/G reaches {worst}, over Ω²/2 = {half}");
        assert!(worst > 0.99 * half, "Ω {omega}: Φ''/G only reaches {worst} of Ω²/2 = {half}");
        let free = Collision { frequency_bound: None, ..leaf };
        let z = 0.2 / 0.18 - 1.0;
        assert!(ratio(&free, z) > half, "Ω {omega}: unbounded Φ''/G {} at ρ 0.2 m", ratio(&free, z));
    }
}

#[test]
fn a_frequency_bound_bounds_a_pressed_crowds_highest_frequency() {
    // §3.2.5's statement for a whole crowd: at rest, the barrier's stiffness matrix K (the
    // Hessian of Σ Φ over the pairs in the robots' positions, the tangential part included)
    // and the forest's metric M (each robot's w_u I plus its pairs' G n nᵀ/s²) satisfy
    // K ⪯ Ω² M, so no mode of the linearized crowd oscillates faster than Ω. Checked on a
    // 2-D hexagonal crowd of 37 robots pressed to 0.195–0.205 m (z ≈ 0.08–0.14), where the
    // unbounded leaf's highest frequency is above Ω.
    let (s, w_u) = (0.18, 10.0);
    let mut rng = Rng::new(43);
    let mut points = Vec::new();
    for a in -3i32..=3 {
        for b in -3i32..=3 {
            if (a + b).abs() <= 3 {
                let (x, y) = (a as f64 + 0.5 * b as f64, b as f64 * 3f64.sqrt() / 2.0);
                points.push([0.2 * x + rng.range(-0.0025, 0.0025), 0.2 * y + rng.range(-0.0025, 0.0025)]);
            }
        }
    }
    let n = points.len();
    let highest = |leaf: &Collision| {
        let mut k = DMatrix::<f64>::zeros(2 * n, 2 * n);
        let mut m = DMatrix::<f64>::identity(2 * n, 2 * n) * w_u;
        for i in 0..n {
            for j in i + 1..n {
                let r = nalgebra::Vector2::new(points[i][0] - points[j][0], points[i][1] - points[j][1]);
                let rho = r.norm();
                if rho >= 0.5 {
                    continue;
                }
                let (nn, z) = (r / rho, rho / s - 1.0);
                let t = leaf.terms_in(z, 0.0);
                let normal = nn * nn.transpose();
                // ∇²_r Φ(z(r)) = Φ'' n nᵀ/s² + Φ' (I − n nᵀ)/(s ρ).
                let hessian = normal * (stiffness(leaf, z) / (s * s))
                    + (nalgebra::Matrix2::identity() - normal) * (t.dphi / (s * rho));
                for (a, b, sign) in [(i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)] {
                    let mut block = k.fixed_view_mut::<2, 2>(2 * a, 2 * b);
                    block += hessian * sign;
                }
                for a in [i, j] {
                    let mut block = m.fixed_view_mut::<2, 2>(2 * a, 2 * a);
                    block += normal * (t.g / (s * s));
                }
            }
        }
        // The largest generalized eigenvalue of (K, M): that of L⁻¹ K L⁻ᵀ, M = L Lᵀ.
        let l = m.cholesky().expect("M is positive definite").l();
        let inverse = l.clone().try_inverse().expect("L is invertible");
        let symmetric = &inverse * k * inverse.transpose();
        symmetric.symmetric_eigenvalues().max()
    };
    for omega in [100.0, 200.0] {
        let bound = omega * omega;
        let with = highest(&bounded(omega));
        assert!(with <= bound, "Ω {omega}: the crowd's highest ω² is {with}, over Ω² = {bound}");
        let without = highest(&Collision { frequency_bound: None, ..bounded(omega) });
        assert!(without > bound, "Ω {omega}: unbounded, the crowd's highest ω² is only {without}");
    }
}

#[test]
fn the_taper_matches_its_definition_in_metres_and_is_twice_differentiable() {
    // τ from SPEC §3.2.1's own form in ρ, t = (ρ − (r_c − h))/h, against Taper's form in
    // z = ρ/s − 1 (rounding only: 1e-12); dτ/dz = s dτ/dρ by central differences of τ (the
    // quintic's fourth derivative is 360/h⁴ ≈ 1e5 for h = 0.25, so h_fd = 1e-5 errs ~1e-6).
    let (r_c, h, s) = (1.0, 0.25, 0.18);
    let taper = Taper::new(r_c, h, s);
    let exact = |rho: f64| {
        let t = ((rho - (r_c - h)) / h).clamp(0.0, 1.0);
        1.0 - (6.0 * t.powi(5) - 15.0 * t.powi(4) + 10.0 * t.powi(3))
    };
    for k in 0..=400 {
        let rho = 0.7 + 0.35 * k as f64 / 400.0;
        let z = rho / s - 1.0;
        let (tau, dtau) = taper.factor(z);
        assert!((tau - exact(rho)).abs() < 1e-12, "ρ = {rho}: τ = {tau}, expected {}", exact(rho));
        let fd = s * (exact(rho + 1e-5) - exact(rho - 1e-5)) / 2e-5;
        assert!((dtau - fd).abs() < 1e-5, "ρ = {rho}: dτ/dz = {dtau}, by differences {fd}");
    }
    // C² at both ends: τ' and τ'' vanish there, so w̃'' is continuous where the taper starts
    // and the leaf meets zero smoothly at the cutoff. τ'' by differences of τ' on each side.
    let z_start = (r_c - h) / s - 1.0;
    for z0 in [z_start, taper.end] {
        for side in [-1.0, 1.0] {
            let z = z0 + side * 1e-7;
            let second = (taper.factor(z + 1e-9).1 - taper.factor(z - 1e-9).1) / 2e-9;
            assert!(taper.factor(z).1.abs() < 1e-9, "τ' at z = {z}");
            assert!(second.abs() < 1e-3, "τ'' = {second} at z = {z}");
        }
    }
}

#[test]
fn beyond_the_cutoff_the_collision_leaf_is_exactly_zero() {
    // SPEC §3.2.1: for ρ ≥ r_c, f = 0, M = 0 and Φ = 0 exactly (not merely small), so a
    // neighbour search gives exactly the all-pairs policy.
    let leaf = tapered();
    let end = leaf.taper.unwrap().end;
    for z in [end, end + 1e-12, end + 0.5, 10.0 * end, 1e6] {
        for zd in [-3.0, -1e-3, 0.0, 2.0] {
            let t = leaf.terms(z, zd);
            let (f, m) = t.force_and_metric(zd, zd);
            assert_eq!((f, m, t.phi, t.g, t.b), (0.0, 0.0, 0.0, 0.0, 0.0), "z = {z}, ż = {zd}");
        }
    }
    // Just inside, the leaf still acts (the taper is not a step).
    let (_, m) = leaf.terms(end - 0.05, -1.0).force_and_metric(-1.0, -1.0);
    assert!(m > 0.0);
    // And without a cutoff the paper's leaf is untouched: w = z⁻⁴ (computed as (1/z)²
    // squared, so it agrees with 1/z⁴ to the rounding of a few operations, 1e-15 relative).
    let paper = Collision::new(1e-5, 1e-8, 0.5);
    let z: f64 = 0.7;
    let w = 1.0 / (z * z * z * z);
    let phi = paper.terms(z, 0.0).phi;
    assert!((phi / (0.5 * 1e-5 * w * w) - 1.0).abs() < 1e-15, "Φ = {phi}");
}

#[test]
fn distance_rmpa_is_its_gds() {
    let leaf = DistanceA { c: 10.0, alpha: 10.0, eta: 50.0 };
    let mut rng = Rng::new(4);
    for _ in 0..100 {
        check("distance RMPa", &leaf, &rng.vector(1, -0.5, 0.5), &rng.vector(1, -1.0, 1.0));
    }
}

#[test]
fn distance_rmpb_is_its_gds_for_both_energies() {
    let mut rng = Rng::new(5);
    for d in [2, 3] {
        for energy in [Energy::Linear, Energy::Squared] {
            let leaf = DistanceB { dim: d, c: 1.0, alpha: 1.0, eta: 2.0, length: 0.4, energy };
            for _ in 0..50 {
                check("distance RMPb", &leaf, &rng.vector(2 * d, -1.0, 1.0), &rng.vector(2 * d, -1.0, 1.0));
            }
        }
    }
}

#[test]
fn goal_rmpa_is_its_gds() {
    let mut rng = Rng::new(6);
    for d in [2, 3] {
        let leaf = GoalA { dim: d, w_u: 10.0, w_l: 0.01, sigma: 0.1, beta: 1.0, alpha: 10.0, eta: 1.0 };
        for _ in 0..100 {
            // Distances from 0.01 to ~1.7 m cover the metric's bump (σ = 0.1) and its tail.
            let z = rng.vector(d, -1.0, 1.0) * rng.range(0.01, 1.0);
            check("goal RMPa", &leaf, &z, &rng.vector(d, -1.0, 1.0));
        }
    }
}

#[test]
fn goal_rmpa_potential_gradient_is_finite_at_the_goal() {
    let leaf = GoalA { dim: 2, w_u: 10.0, w_l: 1.0, sigma: 0.1, beta: 0.1, alpha: 10.0, eta: 1.0 };
    let z = DVector::zeros(2);
    let rmp = leaf.rmp(&z, &DVector::zeros(2));
    assert_eq!(rmp.f, DVector::zeros(2));
    // Near the goal ∇Φ → β w α z (SPEC §3.5): with w = w_u there, 0.1 · 10 · 10 · z.
    let z = DVector::from_vec(vec![1e-9, -2e-9]);
    let expected = &z * (0.1 * 10.0 * 10.0);
    assert!(rel_err(leaf.potential_gradient(&z).as_slice(), expected.as_slice()) < 1e-12);
}

#[test]
fn goal_rmpb_and_damper_are_their_gds() {
    let mut rng = Rng::new(7);
    for d in [2, 3] {
        let goal = GoalB { dim: d, c: 1.0, alpha: 1.0, eta: 2.0 };
        let damper = Damper { dim: d, c: 0.01, eta: 0.01 };
        for _ in 0..50 {
            let (z, zd) = (rng.vector(d, -1.0, 1.0), rng.vector(d, -1.0, 1.0));
            check("goal RMPb", &goal, &z, &zd);
            check("damper", &damper, &z, &zd);
        }
    }
}

#[test]
fn collision_leaf_stays_finite_at_and_inside_the_safety_distance() {
    // SPEC §3.2: z ≤ 0 follows the documented floor; never inf or NaN.
    let leaf = Collision::new(1e-5, 1e-8, 0.2);
    for z in [0.0, -0.5, -1.0, 1e-12] {
        for zd in [-100.0, 0.0, 100.0] {
            let rmp = leaf.rmp(&DVector::from_element(1, z), &DVector::from_element(1, zd));
            assert!(
                rmp.f[0].is_finite() && rmp.m[(0, 0)].is_finite() && rmp.m[(0, 0)] > 0.0,
                "z = {z}, ż = {zd}: {rmp:?}"
            );
        }
    }
}

/// `∫₀^r h` by 5-point Gauss–Legendre on `panels` equal panels (an independent high-accuracy
/// quadrature for the goal potential).
fn gauss_legendre(h: impl Fn(f64) -> f64, r: f64, panels: usize) -> f64 {
    const X: [f64; 5] = [0.0, -0.5384693101056831, 0.5384693101056831, -0.906179845938664, 0.906179845938664];
    const W: [f64; 5] =
        [0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891, 0.2369268850561891];
    let width = r / panels as f64;
    (0..panels)
        .map(|k| {
            let mid = (k as f64 + 0.5) * width;
            X.iter().zip(W).map(|(x, w)| w * h(mid + 0.5 * width * x)).sum::<f64>() * 0.5 * width
        })
        .sum()
}

#[test]
fn goal_rmpa_potential_matches_a_high_accuracy_quadrature_from_0_to_100_sigma() {
    // Φ(r) = ∫₀^r β w(s) tanh(α s) ds, integrated directly on 20,000 panels (exact to ~1e-14),
    // against the split of SPEC §6 (closed-form ln cosh, interpolated bump integral, constant
    // beyond 9σ). The interpolation errs by at most ~1e-8 of the bump's full weight
    // β (w_u − w_l) ∫₀^∞ e^{−s²/2σ²} ds, so 1e-7 of that plus 1e-12 of Φ keeps margin.
    for (sigma, alpha, w_u, w_l) in
        [(0.1, 1.0, 10.0, 0.01), (0.1, 10.0, 10.0, 1.0), (0.05, 50.0, 5.0, 0.5), (1.0, 0.1, 2.0, 1.0)]
    {
        let leaf = GoalA { dim: 2, w_u, w_l, sigma, beta: 0.7, alpha, eta: 1.0 };
        let weight = |s: f64| {
            let gamma = (-s * s / (2.0 * sigma * sigma)).exp();
            gamma * w_u + (1.0 - gamma) * w_l
        };
        let bump_weight = 0.7 * (w_u - w_l) * sigma * (std::f64::consts::PI / 2.0).sqrt();
        for k in 0..=200 {
            let r = k as f64 * 0.5 * sigma;
            let exact = gauss_legendre(|s| 0.7 * weight(s) * (alpha * s).tanh(), r, 20_000);
            let z = DVector::from_vec(vec![r * 0.6, -r * 0.8]);
            let split = leaf.potential(&z);
            let e = (split - exact).abs();
            assert!(
                e <= 1e-7 * bump_weight + 1e-12 * exact.abs(),
                "σ {sigma}, α {alpha}, r = {r}: {split} vs {exact} ({e})"
            );
        }
    }
}

/// The pair at `r` with `ṙ` on the map of scale `s` (offset 1, the collision's).
fn pair(r: &[f64], rd: &DVector<f64>, s: f64) -> PairGeometry {
    PairGeometry::new(DVector::from_column_slice(r), rd.clone(), s, 1.0)
}

#[test]
fn the_gyroscopic_pair_force_is_a_weighted_clockwise_quarter_turn_of_the_closing_velocity() {
    // Hand-derived (§3.2.3): d_S 0.18, cutoff 0.5 m, taper 0.15 m, so τ = 1 up to ρ = 0.35 m
    // and 0 from 0.5 m on; at ρ = 0.425 m (t = ½) τ = ½ exactly. With κ = 0.4 and
    // ṙ = (−2, 1, 0.5): A ṙ = (1, 2, 0).
    let leaf =
        Collision { gyroscopic: 0.4, taper: Some(Taper::new(0.5, 0.15, 0.18)), ..Collision::new(1e-5, 1e-3, 0.2) };
    let rd = DVector::from_vec(vec![-2.0, 1.0, 0.5]);
    let at = |rho: f64| pair(&[rho, 0.0, 0.0], &rd, 0.18);
    let near = leaf.gyroscopic_force(&at(0.3));
    assert!((&near - DVector::from_vec(vec![0.4, 0.8, 0.0])).norm() < 1e-15, "{near}");
    let half = leaf.gyroscopic_force(&at(0.425));
    assert!((&half - DVector::from_vec(vec![0.2, 0.4, 0.0])).norm() < 1e-14, "{half}");
    assert_eq!(leaf.gyroscopic_force(&at(0.5)), DVector::zeros(3), "beyond the cutoff");
    // It does no work on the pair, ṙᵀ F = 0, at every distance and velocity.
    let mut rng = Rng::new(41);
    for _ in 0..200 {
        let rd = rng.vector(3, -3.0, 3.0);
        let f = leaf.gyroscopic_force(&pair(rng.vector(3, -1.0, 1.0).as_slice(), &rd, 0.18));
        assert!(rd.dot(&f).abs() <= 1e-15 * rd.norm_squared(), "power {}", rd.dot(&f));
    }
    // Without a cutoff, or with κ = 0, it is exactly zero (the paper's leaf).
    let untapered = Collision { gyroscopic: 0.4, ..Collision::new(1e-5, 1e-3, 0.2) };
    assert_eq!(untapered.gyroscopic_force(&at(0.3)), DVector::zeros(3));
    assert_eq!(Collision { gyroscopic: 0.0, ..leaf }.gyroscopic_force(&at(0.3)), DVector::zeros(3));
}

/// The anticipatory weight `ψ σ` of §3.2.4 written again from its definition, with the
/// closest approach `p = r + t* ṙ` as a vector (the library takes `|p|` and the offset from
/// `n` and `nᵀṙ`): the independent computation the leaf is checked against.
fn anticipation_by_definition(r: &DVector<f64>, rd: &DVector<f64>, s: f64, horizon: f64, reach: f64) -> f64 {
    let step = |t: f64| {
        let t = t.clamp(0.0, 1.0);
        t * t * t * (t * (6.0 * t - 15.0) + 10.0)
    };
    let rho = r.norm();
    if r.dot(rd) >= 0.0 {
        return 0.0;
    }
    let t = -r.dot(rd) / rd.norm_squared();
    let p = r + rd * t;
    let soon = step(t / (0.05 * horizon)) * (1.0 - step((t - horizon / 2.0) / (horizon / 2.0)));
    let course = 1.0 - step((p.norm() - s) / s);
    let near = 1.0 - step((rho - reach / 2.0) / (reach / 2.0));
    let turned = DVector::from_vec(vec![rd[1], -rd[0], 0.0]).rows(0, r.len()).into_owned();
    let q = turned.dot(&p) / rd.norm();
    let side = (q / (0.25 * s) + 1.0).clamp(-1.0, 1.0);
    soon * course * near * side
}

#[test]
fn the_anticipatory_gyroscopic_force_turns_pairs_on_a_collision_course_to_widen_their_miss() {
    let anticipation = Anticipation { horizon: 2.0, reach: 1.5 };
    let leaf = Collision {
        gyroscopic: 3.0,
        anticipation: Some(anticipation),
        taper: Some(Taper::new(0.5, 0.15, 0.18)),
        ..Collision::new(1e-5, 1e-3, 0.2)
    };
    // Hand-derived, head-on: r = (1, 0), ṙ = (−2, 0), so t* = 0.5 s (ψ's time factor 1),
    // p = 0 (its miss factor 1), q = 0 (σ = 1, keep right), and at ρ = 1 of a 1.5 m reach
    // the reach factor is 1 − S(1/3) = 1 − 17/81 = 64/81: F = 3 · 64/81 · A ṙ, A ṙ = (0, 2).
    let rd = DVector::from_vec(vec![-2.0, 0.0]);
    let f = leaf.gyroscopic_force(&pair(&[1.0, 0.0], &rd, 0.18));
    let expected = DVector::from_vec(vec![0.0, 3.0 * 64.0 / 81.0 * 2.0]);
    assert!((&f - &expected).norm() < 1e-14, "{f} vs {expected}");
    // A pair already passing on the other side is turned the other way: r = (1, −0.1), the
    // same ṙ: p = (0, −0.1), q = −0.1, σ = clamp(−0.1/0.045 + 1) = −1.
    let f = leaf.gyroscopic_force(&pair(&[1.0, -0.1], &rd, 0.18));
    assert!(f[1] < 0.0 && f[0] == 0.0, "{f}");
    // Opening, at the reach, at the horizon, missing by more than 2 s, or at rest: exactly zero.
    let zero = |r: &[f64], rd: &[f64]| leaf.gyroscopic_force(&pair(r, &DVector::from_column_slice(rd), 0.18));
    assert_eq!(zero(&[1.0, 0.0], &[2.0, 0.0]), DVector::zeros(2), "opening");
    assert_eq!(zero(&[1.5, 0.0], &[-2.0, 0.0]), DVector::zeros(2), "at the reach");
    assert_eq!(zero(&[1.0, 0.0], &[-0.5, 0.0]), DVector::zeros(2), "t* = 2 s, the horizon");
    assert_eq!(zero(&[1.0, 0.37], &[-2.0, 0.0]), DVector::zeros(2), "a miss beyond 2 d_S");
    assert_eq!(zero(&[1.0, 0.0], &[0.0, 0.0]), DVector::zeros(2), "at rest");
    // Against the definition on random pairs in 2-D and 3-D, with random scales; workless;
    // and the pair seen from its other robot takes the opposite force.
    let mut rng = Rng::new(43);
    for k in 0..2000 {
        let d = 2 + k % 2;
        let s = rng.range(0.1, 0.4);
        let r = rng.vector(d, -1.6, 1.6);
        let rd = rng.vector(d, -2.0, 2.0);
        let g = PairGeometry::new(r.clone(), rd.clone(), s, 1.0);
        let f = leaf.gyroscopic_force(&g);
        let weight = 3.0 * anticipation_by_definition(&r, &rd, s, 2.0, 1.5);
        let mut expected = DVector::zeros(d);
        expected[0] = weight * rd[1];
        expected[1] = -weight * rd[0];
        // A dozen operations of rounding on O(1) numbers, amplified by S' ≤ 15/8 over
        // widths of 0.25 s ≥ 0.025: 1e-12 absolute is 10⁴ ulps of slack.
        assert!((&f - &expected).norm() <= 1e-12, "{r} {rd}: {f} vs {expected}");
        assert!(rd.dot(&f).abs() <= 1e-15 * rd.norm_squared(), "power {}", rd.dot(&f));
        assert_eq!(leaf.gyroscopic_force(&g.mirrored()), -&f, "the other robot's side");
    }
    // Its reach extends the leaf's: the neighbour search looks as far as 1.5 m.
    assert_eq!(leaf.reach(), 1.5);
    assert_eq!(Collision { anticipation: None, ..leaf }.reach(), 0.5);
}
