//! The counter-based generator (`swarm_rmp::random`, `shaders/philox.wgsl`): Random123's
//! known-answer values for Philox4x32-10 in Rust and in WGSL, and the same words and the same
//! uniforms, bit for bit, from both over a run of counters.

use swarm_rmp::gpu::Gpu;
use swarm_rmp::random::{normal_pair, philox4x32_10, philox_wgsl, unit_open};

/// Random123's `kat_vectors`, the three `philox4x32 10` lines: counter, key, answer.
const KNOWN: [([u32; 4], [u32; 2], [u32; 4]); 3] = [
    ([0, 0, 0, 0], [0, 0], [0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8]),
    ([u32::MAX; 4], [u32::MAX; 2], [0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd]),
    (
        [0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344],
        [0xa4093822, 0x299f31d0],
        [0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1],
    ),
];

fn gpu() -> Gpu {
    Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"))
}

/// Runs Philox on the GPU for each `(counter, key)`: its four words, then the bits of their
/// four uniforms.
fn on_gpu(cases: &[([u32; 4], [u32; 2])]) -> Vec<[u32; 8]> {
    let philox = philox_wgsl();
    let source = format!(
        "{philox}
        @group(0) @binding(0) var<storage, read_write> v: array<u32>; // 8 per case
        @compute @workgroup_size(1) fn main() {{
            for (var o = 0u; o < arrayLength(&v); o += 8u) {{
                let words = philox4x32_10(vec4<u32>(v[o], v[o + 1u], v[o + 2u], v[o + 3u]), vec2<u32>(v[o + 4u], v[o + 5u]));
                for (var c = 0u; c < 4u; c++) {{
                    v[o + c] = words[c];
                    v[o + 4u + c] = bitcast<u32>(unit_open(words[c]));
                }}
            }}
        }}"
    );
    let input: Vec<u32> = cases.iter().flat_map(|(c, k)| [c[0], c[1], c[2], c[3], k[0], k[1], 0, 0]).collect();
    let output = gpu().run_once(&source, &input).unwrap();
    output.chunks_exact(8).map(|c| c.try_into().unwrap()).collect()
}

#[test]
fn philox_gives_random123_known_answers_in_rust_and_in_wgsl() {
    for (counter, key, answer) in KNOWN {
        assert_eq!(philox4x32_10(counter, key), answer, "Rust, counter {counter:08x?}");
    }
    let cases: Vec<_> = KNOWN.iter().map(|&(c, k, _)| (c, k)).collect();
    for (got, (counter, _, answer)) in on_gpu(&cases).iter().zip(KNOWN) {
        assert_eq!(got[..4], answer, "WGSL, counter {counter:08x?}");
    }
}

#[test]
fn the_gpu_draws_the_cpus_words_and_uniforms_bit_for_bit() {
    // 4,096 counters of the kind a run names (a running index, a rollout, a step), under a
    // key whose words carry every bit pattern class (high bits set, low bits set): every word
    // and every uniform identical, and every uniform strictly inside (0, 1).
    let cases: Vec<([u32; 4], [u32; 2])> = (0..4096u32)
        .map(|i| ([i, i / 64, 0xffff_fff0 + i % 16, i.wrapping_mul(0x9e37_79b9)], [0xdead_beef, 7]))
        .collect();
    for (got, (counter, key)) in on_gpu(&cases).iter().zip(&cases) {
        let words = philox4x32_10(*counter, *key);
        assert_eq!(got[..4], words, "counter {counter:08x?}");
        for (bits, word) in got[4..].iter().zip(words) {
            let u = unit_open(word);
            assert_eq!(*bits, u.to_bits(), "uniform of {word:08x}");
            assert!(u > 0.0 && u < 1.0);
        }
    }
    // The extremes of the map to (0, 1).
    assert_eq!(unit_open(0), 0.5 / 16_777_216.0);
    assert_eq!(unit_open(u32::MAX), 1.0 - 0.5 / 16_777_216.0);
}

#[test]
fn normal_draws_agree_between_cpu_and_gpu_and_have_unit_variance() {
    // The GPU computes Box–Muller in f32 and the CPU in f64 from the same uniforms: within
    // 1e-4 (r ≤ 5.9 and θ in (−π, π) carry f32's 6e-8 relative rounding; lavapipe's log, sin
    // and cos are within a few ulp, far inside WGSL's own 2⁻¹¹ bound for sin and cos).
    let cases: Vec<([u32; 4], [u32; 2])> = (0..4096u32).map(|i| ([i, 3, 0, 0], [11, 0])).collect();
    let philox = philox_wgsl();
    let source = format!(
        "{philox}
        @group(0) @binding(0) var<storage, read_write> v: array<u32>; // 6 words in, 2 floats out
        @compute @workgroup_size(1) fn main() {{
            for (var o = 0u; o < arrayLength(&v); o += 6u) {{
                let w = philox4x32_10(vec4<u32>(v[o], v[o + 1u], v[o + 2u], v[o + 3u]), vec2<u32>(v[o + 4u], v[o + 5u]));
                let z = normal_pair(w.x, w.y);
                v[o] = bitcast<u32>(z.x);
                v[o + 1u] = bitcast<u32>(z.y);
            }}
        }}"
    );
    let input: Vec<u32> = cases.iter().flat_map(|(c, k)| [c[0], c[1], c[2], c[3], k[0], k[1]]).collect();
    let output = gpu().run_once(&source, &input).unwrap();
    for (got, (counter, key)) in output.chunks_exact(6).zip(&cases) {
        let w = philox4x32_10(*counter, *key);
        let want = normal_pair(w[0], w[1]);
        for (g, c) in got[..2].iter().zip(want) {
            assert!((f32::from_bits(*g) as f64 - c).abs() < 1e-4, "counter {counter:?}: {} vs {c}", f32::from_bits(*g));
        }
    }
    // 2·10⁵ draws from fixed counters: mean within 0.015 of 0 and variance within 0.025 of 1
    // (about five standard errors, 1/√n and √(2/n)), and a fourth moment near 3.
    let draws: Vec<f64> = (0..100_000u32)
        .flat_map(|i| {
            let w = philox4x32_10([i, 0, 0, 0], [2026, 12]);
            normal_pair(w[0], w[1])
        })
        .collect();
    let n = draws.len() as f64;
    let mean = draws.iter().sum::<f64>() / n;
    let var = draws.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / n;
    let fourth = draws.iter().map(|z| (z - mean).powi(4)).sum::<f64>() / n;
    assert!(mean.abs() < 0.015 && (var - 1.0).abs() < 0.025, "mean {mean}, variance {var}");
    assert!((fourth - 3.0).abs() < 0.15, "fourth moment {fourth}");
}
