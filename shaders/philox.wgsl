// A counter-based random generator: Philox4x32-10 (Salmon et al., SC 2011) of a 128-bit
// counter under a 64-bit key, four uniform 32-bit words, the uniform in (0, 1) the host
// derives from a word (the same bits), and normal draws from two words (the same to f32's
// rounding). Its 64-bit products are mulhilo.wgsl's. CPU twin: src/random.rs.
#import mulhilo

const PHILOX_M0: u32 = 0xD2511F53u;
const PHILOX_M1: u32 = 0xCD9E8D57u;
const PHILOX_W0: u32 = 0x9E3779B9u;
const PHILOX_W1: u32 = 0xBB67AE85u;

fn philox4x32_10(counter: vec4<u32>, key: vec2<u32>) -> vec4<u32> {
    var c = counter;
    var k = key;
    for (var r = 0u; r < 10u; r++) {
        if r > 0u {
            k = k + vec2<u32>(PHILOX_W0, PHILOX_W1);
        }
        let p0 = mulhilo(PHILOX_M0, c.x);
        let p1 = mulhilo(PHILOX_M1, c.z);
        c = vec4<u32>(p1.x ^ c.y ^ k.x, p1.y, p0.x ^ c.w ^ k.y, p0.y);
    }
    return c;
}

// A uniform in (0, 1): the word's top 24 bits and a half, times 2⁻²⁴ (exact in f32).
fn unit_open(word: u32) -> f32 {
    return (f32(word >> 8u) + 0.5) * (1.0 / 16777216.0);
}

// Two standard normal draws by Box–Muller, the angle in (−π, π).
fn normal_pair(w0: u32, w1: u32) -> vec2<f32> {
    let r = sqrt(-2.0 * log(unit_open(w0)));
    let theta = 6.283185307179586 * (unit_open(w1) - 0.5);
    return r * vec2<f32>(cos(theta), sin(theta));
}
