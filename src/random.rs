//! A counter-based random generator, the same in Rust and in WGSL (`shaders/philox.wgsl`, its
//! twin): Philox4x32-10 (Salmon, Moraes, Dror and Shaw, "Parallel random numbers: as easy as
//! 1, 2, 3", SC 2011). A draw is a pure function of a 128-bit counter and a 64-bit key, so a
//! randomized run can name each of its draws (say, by seed, rollout, step, robot and
//! component) and get the same bits on any backend, in any order, on any number of threads,
//! with no state to carry between them.
//!
//! ```
//! use swarm_rmp::random::{philox4x32_10, unit_open};
//! let words = philox4x32_10([0, 0, 0, 0], [0, 0]);
//! assert_eq!(words, [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8]);
//! let u = unit_open(words[0]);
//! assert!(u > 0.0 && u < 1.0);
//! ```

/// The generator in WGSL (`shaders/philox.wgsl` after `shaders/mulhilo.wgsl`, the 64-bit
/// products it is built on): `philox4x32_10(counter: vec4<u32>, key:
/// vec2<u32>) -> vec4<u32>`, `unit_open(word: u32) -> f32` and `normal_pair(w0: u32, w1: u32)
/// -> vec2<f32>`, for shaders to include.
pub fn philox_wgsl() -> String {
    crate::batch::shaders::assemble(&["philox"])
}

/// Philox's multipliers.
const M0: u32 = 0xD251_1F53;
const M1: u32 = 0xCD9E_8D57;
/// Philox's key increments (the golden ratio and √3 − 1, in 32 bits).
const W0: u32 = 0x9E37_79B9;
const W1: u32 = 0xBB67_AE85;
/// Rounds of Philox4x32-10.
const ROUNDS: usize = 10;

/// The high and low words of the 64-bit product `a b`.
fn mulhilo(a: u32, b: u32) -> (u32, u32) {
    let product = a as u64 * b as u64;
    ((product >> 32) as u32, product as u32)
}

/// Philox4x32-10 of `counter` under `key`: four independent uniform 32-bit words.
pub fn philox4x32_10(counter: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let (mut c, mut k) = (counter, key);
    for round in 0..ROUNDS {
        if round > 0 {
            k = [k[0].wrapping_add(W0), k[1].wrapping_add(W1)];
        }
        let (hi0, lo0) = mulhilo(M0, c[0]);
        let (hi1, lo1) = mulhilo(M1, c[2]);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
    }
    c
}

/// Two independent standard normal draws from two random words: the Box–Muller transform of
/// their uniforms ([`unit_open`]), `√(−2 ln u₀) (cos θ, sin θ)` with `θ = 2π (u₁ − ½)` in
/// (−π, π), where GPUs' sine and cosine are accurate. In f64 here; the WGSL twin computes the
/// same in f32.
pub fn normal_pair(w0: u32, w1: u32) -> [f64; 2] {
    let (u0, u1) = (unit_open(w0) as f64, unit_open(w1) as f64);
    let r = (-2.0 * u0.ln()).sqrt();
    let theta = std::f64::consts::TAU * (u1 - 0.5);
    [r * theta.cos(), r * theta.sin()]
}

/// The generator's key for a 64-bit seed: its low and high words.
pub fn key(seed: u64) -> [u32; 2] {
    [seed as u32, (seed >> 32) as u32]
}

/// Four independent standard normal draws from the four words of counter `counter` under
/// `key`: [`normal_pair`] of the first two, then of the last two.
pub fn normals(counter: [u32; 4], key: [u32; 2]) -> [f64; 4] {
    let w = philox4x32_10(counter, key);
    let ([a, b], [c, d]) = (normal_pair(w[0], w[1]), normal_pair(w[2], w[3]));
    [a, b, c, d]
}

/// A uniform in the open interval (0, 1) from a random word: its top 24 bits and a half, times
/// 2⁻²⁴. Exact in `f32` (so the same bits on every backend) and never 0 or 1, so a logarithm
/// of it is finite.
pub fn unit_open(word: u32) -> f32 {
    ((word >> 8) as f32 + 0.5) * (1.0 / (1u32 << 24) as f32)
}
