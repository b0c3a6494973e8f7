//! This CPU's floating-point peak, so that a benchmark's achieved GFLOP/s is a fraction of
//! something: the nominal peak from `/proc/cpuinfo` (cores × fp32 lanes of the widest vector ×
//! 2 for a fused multiply-add × the clock) and the peak libtorch measures on a large fp32
//! matrix product, the kernel that comes nearest it.

use std::time::Instant;

use serde::Serialize;
use tch::{Device, Kind, Tensor};

/// The nominal and the measured peak.
#[derive(Debug, Clone, Serialize)]
pub struct CpuPeak {
    /// Cores libtorch computes on (its intra-op threads).
    pub cores: i32,
    /// The widest vector the flags name: 512 (`avx512f`), 256 (`avx2`) or 128 bits.
    pub vector_bits: u32,
    /// Whether the CPU has fused multiply-add (`fma`): two operations an instruction.
    pub fma: bool,
    /// `cpu MHz` of `/proc/cpuinfo`, in GHz (0 where it does not say).
    pub clock_ghz: f64,
    /// cores × vector_bits / 32 × (2 with FMA) × clock: one vector FMA a cycle a core. A core
    /// with two full-width FMA units (Intel's server cores) issues twice that; AMD's Zen 4
    /// issues its 512-bit FMA as two 256-bit halves, which is this count.
    pub nominal_gflops: f64,
    /// The side of the square fp32 matrices multiplied.
    pub matmul_size: i64,
    /// 2 n³ over the median time of the product.
    pub measured_gflops: f64,
}

/// Reads the nominal peak and measures the matrix product's, `repeats` times after one
/// untimed product.
pub fn cpu_peak(repeats: usize) -> CpuPeak {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let (vector_bits, fma, clock_ghz) = vector_and_clock(&cpuinfo);
    let cores = tch::get_num_threads();
    let nominal_gflops =
        cores as f64 * (vector_bits / 32) as f64 * if fma { 2.0 } else { 1.0 } * clock_ghz;
    const SIZE: i64 = 2048;
    let a = Tensor::ones([SIZE, SIZE], (Kind::Float, Device::Cpu));
    let b = Tensor::ones([SIZE, SIZE], (Kind::Float, Device::Cpu));
    let _warm_up = a.matmul(&b);
    let times: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let started = Instant::now();
            let _product = a.matmul(&b);
            started.elapsed().as_secs_f64()
        })
        .collect();
    let seconds = crate::stats::median(&times).unwrap_or(f64::NAN);
    CpuPeak {
        cores,
        vector_bits,
        fma,
        clock_ghz,
        nominal_gflops,
        matmul_size: SIZE,
        measured_gflops: 2.0 * (SIZE as f64).powi(3) / seconds / 1e9,
    }
}

/// The widest vector's bits, whether there is FMA, and the clock in GHz, from the text of
/// `/proc/cpuinfo` (its first processor's `flags` and `cpu MHz`).
fn vector_and_clock(cpuinfo: &str) -> (u32, bool, f64) {
    let field = |name: &str| {
        cpuinfo
            .lines()
            .find(|line| line.split(':').next().is_some_and(|key| key.trim() == name))
            .and_then(|line| line.split_once(':'))
            .map(|(_, value)| value.trim().to_string())
            .unwrap_or_default()
    };
    let flags = field("flags");
    let has = |flag: &str| flags.split_whitespace().any(|word| word == flag);
    let vector_bits = if has("avx512f") {
        512
    } else if has("avx2") {
        256
    } else {
        128
    };
    let clock_ghz = field("cpu MHz").parse::<f64>().unwrap_or(0.0) / 1e3;
    (vector_bits, has("fma"), clock_ghz)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_vector_width_fma_and_clock_are_read_from_cpuinfo() {
        let zen4 = "processor\t: 0\ncpu MHz\t\t: 2596.140\nflags\t\t: fpu sse2 fma avx2 avx512f\n";
        let (bits, fma, ghz) = super::vector_and_clock(zen4);
        assert_eq!((bits, fma), (512, true));
        assert!((ghz - 2.59614).abs() < 1e-12, "{ghz}");
        let older = "cpu MHz : 3000.0\nflags : sse2 avx avx2 avx512fp16x\n";
        assert_eq!(super::vector_and_clock(older), (256, false, 3.0));
        assert_eq!(super::vector_and_clock(""), (128, false, 0.0));
    }
}
