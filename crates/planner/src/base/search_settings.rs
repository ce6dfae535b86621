//! The task format's optimiser settings ([`task::SwarmSettings`], [`task::RefineSettings`])
//! mapped onto the generic optimisers' own (`pso::Settings`, `cmaes::Settings`), field by
//! field: the file format belongs to `stewart-task`, the optimisers know no file.

/// The swarm settings of a task section, as the `pso` crate takes them.
pub(crate) fn swarm(s: &task::SwarmSettings) -> pso::Settings {
    pso::Settings {
        particles: s.particles,
        max_iterations: s.max_iterations,
        max_evaluations: s.max_evaluations,
        target_cost: s.target_cost,
        stall: s.stall.map(|t| pso::Stall {
            iterations: t.iterations,
            tolerance: t.tolerance,
        }),
        chapter_stop: s.chapter_stop,
        variant: match s.variant {
            task::Variant::Chapter => pso::Variant::Chapter,
            task::Variant::Spso2011 => pso::Variant::Spso2011,
            task::Variant::Spso2011Hypersphere => pso::Variant::Spso2011Hypersphere,
            task::Variant::Custom {
                inertia,
                cognitive,
                social,
            } => pso::Variant::Custom {
                inertia,
                cognitive,
                social,
            },
            task::Variant::LinearInertia {
                start,
                end,
                cognitive,
                social,
            } => pso::Variant::LinearInertia {
                start,
                end,
                cognitive,
                social,
            },
        },
        topology: match s.topology {
            task::Topology::Global => pso::Topology::Global,
            task::Topology::Ring { neighbours } => pso::Topology::Ring { neighbours },
            task::Topology::GrowingRing { neighbours } => pso::Topology::GrowingRing { neighbours },
        },
        velocity_clamp: match s.velocity_clamp {
            task::VelocityClamp::None => pso::VelocityClamp::None,
            task::VelocityClamp::Absolute(v) => pso::VelocityClamp::Absolute(v),
            task::VelocityClamp::RangeFraction(f) => pso::VelocityClamp::RangeFraction(f),
        },
        initial_velocity: match s.initial_velocity {
            task::InitialVelocity::Zero => pso::InitialVelocity::Zero,
            task::InitialVelocity::Uniform => pso::InitialVelocity::Uniform,
            task::InitialVelocity::HalfDifference => pso::InitialVelocity::HalfDifference,
        },
        random: match s.random {
            task::RandomDistribution::Uniform => pso::RandomDistribution::Uniform,
            task::RandomDistribution::HalfNormal => pso::RandomDistribution::HalfNormal,
            task::RandomDistribution::Normal => pso::RandomDistribution::Normal,
        },
        bound_handling: match s.bound_handling {
            task::BoundHandling::Clamp => pso::BoundHandling::Clamp,
            task::BoundHandling::Reflect => pso::BoundHandling::Reflect,
        },
        seed: s.seed,
        record_history: s.record_history,
        archive: s.archive.map(|a| pso::Archive {
            capacity: a.capacity,
            separation: a.separation,
        }),
    }
}

/// The refinement settings of a task section, as the `cmaes` crate takes them.
pub(crate) fn cmaes(s: &task::RefineSettings) -> cmaes::Settings {
    cmaes::Settings {
        evaluations: s.evaluations,
        sigma: s.sigma,
        population: s.population,
        tol_x: s.tol_x,
        tol_fun: s.tol_fun,
        seed: s.seed,
    }
}
