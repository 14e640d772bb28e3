//! The float64 pipeline's own elementary functions (`shaders/real_f64.wgsl`): computed on the
//! adapter and compared with Rust's `f64` (libm), and no stage calling a GLSL.std.450
//! function that SPIR-V defines for 32-bit floats only.

use swarm_rmp::batch::gpu::GpuReal;
use swarm_rmp::batch::{shader_source, STAGES};
use swarm_rmp::gpu::Gpu;

/// Runs `real_exp`, `real_expm1`, `real_log1p`, `real_tanh` and `real_sincos` of the float64
/// prelude on `xs`, six values per input.
fn on_device(gpu: &Gpu, xs: &[f64]) -> Vec<[f64; 6]> {
    let source = format!(
        "{}\n{}",
        <f64 as GpuReal>::PRELUDE,
        r#"
@group(0) @binding(0) var<storage, read_write> v: array<f64>; // xs [n], then six values each
@compute @workgroup_size(1)
fn main() {
    let n = arrayLength(&v) / 7u;
    for (var k = 0u; k < n; k++) {
        let x = v[k];
        let sc = real_sincos(x);
        let o = n + 6u * k;
        v[o] = real_exp(x);
        v[o + 1u] = real_expm1(x);
        v[o + 2u] = real_log1p(clamp(abs(x), 0.0, 1.0));
        v[o + 3u] = real_tanh(x);
        v[o + 4u] = sc.x;
        v[o + 5u] = sc.y;
    }
}
"#
    );
    let mut values = xs.to_vec();
    values.resize(7 * xs.len(), 0.0);
    let out = gpu.run_once(&source, &values).unwrap();
    out[xs.len()..].chunks_exact(6).map(|c| c.try_into().unwrap()).collect()
}

#[test]
fn the_float64_elementary_functions_agree_with_libm() {
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("the GPU tests need an adapter: {e}"));
    if !gpu.f64 {
        eprintln!("{} has no float64 in shaders: nothing to check", gpu.info.name);
        return;
    }
    // Arguments the stages pass (goal weights e^(−r²/2σ²), tanh(α r), ln cosh, angles ω t + φ
    // of circling goals) and beyond: tiny, around the reduction boundaries, large.
    let mut xs: Vec<f64> = vec![0.0, 1e-300, -1e-20, 1e-9, -3e-5, 0.3465, 0.3466, -0.3466, 0.5, -0.75];
    xs.extend((0..400).map(|k| -40.0 + 0.2 * k as f64 + 1e-3 * (k % 7) as f64)); // −40 … 40
    xs.extend((0..200).map(|k| -700.0 + 7.0 * k as f64 + 0.123)); // exp over its range
    xs.extend((0..100).map(|k| 1e3 * k as f64 + 0.7)); // angles up to 1e5 rad
    let got = on_device(&gpu, &xs);
    // Tolerances: a few units in the last place (ε = 2.2e-16) relative, for each function's
    // series and reduction; sin and cos absolute, scaled by the size of the angle (k π/2 is
    // subtracted with a 33-bit π/2 plus its remainder).
    let eps = f64::EPSILON;
    for (&x, g) in xs.iter().zip(&got) {
        let relative = |name: &str, value: f64, exact: f64, ulps: f64| {
            let scale = exact.abs().max(f64::MIN_POSITIVE);
            assert!(
                (value - exact).abs() <= ulps * eps * scale,
                "{name}({x:e}) = {value:e}, libm {exact:e} ({:.1} ulp)",
                (value - exact).abs() / (eps * scale)
            );
        };
        if x < 709.0 && x > -708.0 {
            relative("exp", g[0], x.exp(), 4.0);
        }
        if x < 709.0 {
            relative("expm1", g[1], x.exp_m1(), 4.0);
        }
        let y = x.abs().clamp(0.0, 1.0);
        relative("log1p", g[2], y.ln_1p(), 4.0);
        relative("tanh", g[3], x.tanh(), 4.0);
        let angle_error = 4.0 * eps * (1.0 + x.abs() * 1e-3);
        assert!((g[4] - x.sin()).abs() <= angle_error, "sin({x:e}) = {:e}, libm {:e}", g[4], x.sin());
        assert!((g[5] - x.cos()).abs() <= angle_error, "cos({x:e}) = {:e}, libm {:e}", g[5], x.cos());
    }
}

#[test]
fn no_float64_stage_calls_a_32_bit_only_function() {
    // GLSL.std.450 defines these for 16- and 32-bit floats only: a float64 stage must use the
    // prelude's real_* instead. naga's own validator lets them through.
    use naga::MathFunction::*;
    let forbidden = [Exp, Exp2, Log, Log2, Pow, Sin, Cos, Tan, Asin, Acos, Atan, Atan2, Sinh, Cosh, Tanh, Asinh];
    for (index, (name, _)) in STAGES.iter().enumerate() {
        let source = shader_source::<f64>(index);
        let module = naga::front::wgsl::parse_str(&source).unwrap();
        let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::FLOAT64)
            .validate(&module)
            .unwrap();
        let functions = module.functions.iter().map(|(h, f)| (f, &info[h]));
        let entries = module.entry_points.iter().enumerate().map(|(k, e)| (&e.function, info.get_entry_point(k)));
        for (function, types) in functions.chain(entries) {
            for (handle, expression) in function.expressions.iter() {
                if let naga::Expression::Math { fun, arg, .. } = expression {
                    let width = types[*arg].ty.inner_with(&module.types).scalar().map(|s| s.width);
                    assert!(
                        !(forbidden.contains(fun) && width == Some(8)),
                        "{name}: {fun:?} on float64 in {:?} ({handle:?})",
                        function.name
                    );
                }
            }
        }
    }
}
