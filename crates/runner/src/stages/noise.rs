//! A small deterministic source of Gaussian noise for the sensor model: SplitMix64 (Steele, Lea & Flood
//! 2014) for uniform 64-bit words, the Box–Muller transform for standard normal samples. Written here rather
//! than taken from `rand` so that a seed gives the same stream whatever crate versions the lock file holds
//! (`rand`'s `StdRng` promises no stable stream across versions).

/// A seeded stream of standard normal samples.
#[derive(Debug, Clone)]
pub struct Gaussian {
    state: u64,
    /// The second sample of the last Box–Muller pair.
    spare: Option<f64>,
}

impl Gaussian {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    /// The next 64-bit word (SplitMix64).
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample in (0, 1] (53 random bits; never 0, so its logarithm is finite).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal sample: Box–Muller, `√(−2 ln u₁) (cos 2πu₂, sin 2πu₂)`, the pair used in turn.
    pub fn standard(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let phi = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * phi.sin());
        r * phi.cos()
    }

    /// A sample of N(0, σ²); exactly 0 without drawing when `std` is 0 (perfect sensing draws nothing).
    pub fn sample(&mut self, std: f64) -> f64 {
        if std == 0.0 {
            0.0
        } else {
            std * self.standard()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean, variance and the fraction beyond 2σ of 200 000 samples match N(0, 1). Tolerances: 5 standard
    /// errors of each statistic (σ/√n for the mean, √(2/n) for the variance, √(p(1−p)/n) for the tail
    /// fraction p = 0.0455).
    #[test]
    fn samples_are_standard_normal() {
        let n = 200_000;
        let mut g = Gaussian::new(7);
        let xs: Vec<f64> = (0..n).map(|_| g.standard()).collect();
        let nf = n as f64;
        let mean = xs.iter().sum::<f64>() / nf;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0);
        let tail = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / nf;
        assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(),
            "variance {var}"
        );
        let p = 0.0455;
        assert!(
            (tail - p).abs() < 5.0 * (p * (1.0 - p) / nf).sqrt(),
            "tail {tail}"
        );
    }

    #[test]
    fn a_seed_gives_one_stream_and_zero_std_draws_nothing() {
        let (mut a, mut b) = (Gaussian::new(3), Gaussian::new(3));
        let mut c = Gaussian::new(4);
        let sa: Vec<f64> = (0..5).map(|_| a.standard()).collect();
        let sb: Vec<f64> = (0..5).map(|_| b.standard()).collect();
        assert_eq!(sa, sb);
        assert_ne!(sa[0], c.standard());
        let mut d = Gaussian::new(3);
        assert_eq!(d.sample(0.0), 0.0);
        assert_eq!(
            d.standard(),
            sa[0],
            "a zero std leaves the stream where it was"
        );
    }
}
