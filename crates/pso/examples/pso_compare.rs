//! Compares this crate's PSO variants with argmin's `ParticleSwarm` at an
//! equal budget (40 particles × 350 iterations, i.e. 14 040 evaluations each)
//! on sphere, Rosenbrock and Rastrigin in 12 and 30 dimensions.
//!
//! ```text
//! cargo run --release -p stewart-pso --example pso_compare [-- --seeds N] [--first-seed S] [--quick]
//! ```
//!
//! Bounds: sphere and Rastrigin ±5.12, Rosenbrock ±5 in every dimension.
//! `--quick`: at most 5 seeds, 12-D only.
//!
//! Prints a markdown table: median and worst final cost over the seeds, and
//! the mean wall time per iteration (objective included, one thread).

use std::time::Instant;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::particleswarm::ParticleSwarm;
use pso::{
    BoundHandling, Bounds, InitialVelocity, Settings, Solver, Topology, Variant, VelocityClamp,
};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

const PARTICLES: usize = 40;
const ITERATIONS: usize = 350;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}

struct Function {
    name: &'static str,
    f: fn(&[f64]) -> f64,
    half_width: f64,
}

const FUNCTIONS: [Function; 3] = [
    Function {
        name: "sphere",
        f: sphere,
        half_width: 5.12,
    },
    Function {
        name: "rosenbrock",
        f: rosenbrock,
        half_width: 5.0,
    },
    Function {
        name: "rastrigin",
        f: rastrigin,
        half_width: 5.12,
    },
];

struct ArgminProblem(fn(&[f64]) -> f64);

impl CostFunction for ArgminProblem {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok((self.0)(p))
    }
}

/// Runs one optimiser on (function, bounds, seed) → (final cost, iterations done).
type RunFn = Box<dyn Fn(fn(&[f64]) -> f64, &Bounds, u64) -> (f64, usize)>;

/// One contender: a name and how to run it.
struct Contender {
    name: String,
    run: RunFn,
}

fn ours(name: &str, settings: Settings) -> Contender {
    Contender {
        name: name.to_string(),
        run: Box::new(move |f, bounds, seed| {
            let s = Settings {
                seed,
                ..settings.clone()
            };
            let r = Solver::new(&s, bounds)
                .run_sequential(&f)
                .expect("valid settings");
            (r.best_cost, r.iterations)
        }),
    }
}

fn argmin_default() -> Contender {
    Contender {
        name: "argmin ParticleSwarm (defaults)".to_string(),
        run: Box::new(|f, bounds, seed| {
            let solver = ParticleSwarm::new(
                (bounds.lower().to_vec(), bounds.upper().to_vec()),
                PARTICLES,
            )
            .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
            let res = Executor::new(ArgminProblem(f), solver)
                .configure(|s| s.max_iters(ITERATIONS as u64))
                .run()
                .expect("argmin run");
            let state = res.state();
            (state.get_best_cost(), state.get_iter() as usize)
        }),
    }
}

fn contenders() -> Vec<Contender> {
    let base = Settings {
        particles: PARTICLES,
        max_iterations: ITERATIONS,
        ..Settings::default()
    };
    vec![
        ours(
            "ours Chapter as written (defaults, v_max = 0.8)",
            base.clone(),
        ),
        ours(
            "ours Chapter, v_max = 0.1·range",
            Settings {
                velocity_clamp: VelocityClamp::RangeFraction(0.1),
                ..base.clone()
            },
        ),
        ours(
            "ours Spso2011 global",
            Settings {
                variant: Variant::Spso2011,
                velocity_clamp: VelocityClamp::None,
                initial_velocity: InitialVelocity::HalfDifference,
                ..base.clone()
            },
        ),
        ours(
            "ours Spso2011 global, v_max = 0.2·range (former planner default)",
            Settings {
                variant: Variant::Spso2011,
                velocity_clamp: VelocityClamp::RangeFraction(0.2),
                ..base.clone()
            },
        ),
        ours(
            "ours Spso2011 ring k=1",
            Settings {
                variant: Variant::Spso2011,
                topology: Topology::Ring { neighbours: 1 },
                velocity_clamp: VelocityClamp::None,
                initial_velocity: InitialVelocity::HalfDifference,
                ..base.clone()
            },
        ),
        ours(
            "ours Spso2011, growing ring k=3, v_max = 0.1·range, reflect",
            Settings {
                variant: Variant::Spso2011,
                topology: Topology::GrowingRing { neighbours: 3 },
                velocity_clamp: VelocityClamp::RangeFraction(0.1),
                initial_velocity: InitialVelocity::HalfDifference,
                bound_handling: BoundHandling::Reflect,
                ..base.clone()
            },
        ),
        ours(
            "ours Spso2011Hypersphere global",
            Settings {
                variant: Variant::Spso2011Hypersphere,
                velocity_clamp: VelocityClamp::None,
                initial_velocity: InitialVelocity::HalfDifference,
                ..base.clone()
            },
        ),
        ours(
            "ours Spso2011Hypersphere, growing ring k=3, v_max = 0.1·range, reflect",
            Settings {
                variant: Variant::Spso2011Hypersphere,
                topology: Topology::GrowingRing { neighbours: 3 },
                velocity_clamp: VelocityClamp::RangeFraction(0.1),
                initial_velocity: InitialVelocity::HalfDifference,
                bound_handling: BoundHandling::Reflect,
                ..base.clone()
            },
        ),
        argmin_default(),
    ]
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let mut seeds = 20u64;
    let mut first_seed = 0u64;
    let mut quick = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--seeds" => {
                seeds = args
                    .next()
                    .and_then(|s| s.parse().ok())
                    .expect("--seeds needs a number")
            }
            "--first-seed" => {
                first_seed = args
                    .next()
                    .and_then(|s| s.parse().ok())
                    .expect("--first-seed needs a number")
            }
            "--quick" => quick = true,
            other => panic!("unknown argument {other}; use --seeds N, --first-seed S or --quick"),
        }
    }
    if quick {
        seeds = seeds.min(5);
    }
    let dims: &[usize] = if quick { &[12] } else { &[12, 30] };

    let contenders = contenders();
    println!(
        "{PARTICLES} particles × {ITERATIONS} iterations, {seeds} seeds ({first_seed}..{}); \
         cells: median / worst final cost; last column: mean µs per iteration \
         (objective included, one thread)\n",
        first_seed + seeds
    );
    let mut header = String::from("| optimiser |");
    let mut rule = String::from("|---|");
    for &d in dims {
        for f in &FUNCTIONS {
            header.push_str(&format!(" {}-{d} |", f.name));
            rule.push_str("---|");
        }
    }
    header.push_str(" µs/iter |");
    rule.push_str("---|");
    println!("{header}\n{rule}");
    for c in &contenders {
        let mut line = format!("| {} |", c.name);
        let mut total_time = 0.0;
        let mut total_iters = 0usize;
        for &d in dims {
            for f in &FUNCTIONS {
                let bounds = Bounds::uniform(d, -f.half_width, f.half_width).expect("bounds");
                let mut costs = Vec::with_capacity(seeds as usize);
                for seed in first_seed..first_seed + seeds {
                    let t = Instant::now();
                    let (cost, iters) = (c.run)(f.f, &bounds, seed);
                    total_time += t.elapsed().as_secs_f64();
                    total_iters += iters;
                    costs.push(cost);
                }
                let worst = costs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let med = median(&mut costs);
                line.push_str(&format!(" {} / {} |", fmt(med), fmt(worst)));
            }
        }
        line.push_str(&format!(" {:.1} |", 1e6 * total_time / total_iters as f64));
        println!("{line}");
    }
}

fn fmt(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-2 || v.abs() >= 1e5 {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}
