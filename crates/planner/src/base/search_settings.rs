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

#[cfg(test)]
mod tests {
    //! The task format keeps its own copy of the optimisers' range checks (it may not
    //! depend on `pso` or `cmaes`); these tests pin each copy to its original: for every
    //! setting broken once, the task's check and the optimiser's own validation of the
    //! mapped settings refuse it naming the same setting with the same words.

    use super::{cmaes, swarm};
    use task::{Archive, Stall, SwarmSettings, TaskError, Topology, Variant, VelocityClamp};

    /// A refusal: the setting named and the problem, or `None` for accepted settings.
    type Verdict = Option<(String, String)>;

    /// The task check's verdict and the `pso` crate's on the mapped settings.
    fn verdicts(s: &SwarmSettings) -> (Verdict, Verdict) {
        let ours = s.check().err().map(|(f, p)| (f.to_owned(), p));
        let theirs = swarm(s).validate().err().map(|e| match e {
            pso::PsoError::InvalidSetting { setting, problem } => (setting.to_owned(), problem),
            other => panic!("not a setting error: {other}"),
        });
        (ours, theirs)
    }

    #[test]
    fn the_swarm_check_refuses_what_pso_refuses_in_the_same_words() {
        let base = task::default_optimizer();
        let cases: Vec<(&str, SwarmSettings)> = vec![
            ("default", base.clone()),
            (
                "particles",
                SwarmSettings {
                    particles: 0,
                    ..base.clone()
                },
            ),
            (
                "max_evaluations",
                SwarmSettings {
                    max_evaluations: Some(3),
                    ..base.clone()
                },
            ),
            (
                "target_cost",
                SwarmSettings {
                    target_cost: Some(f64::NAN),
                    ..base.clone()
                },
            ),
            (
                "stall.iterations",
                SwarmSettings {
                    stall: Some(Stall {
                        iterations: 0,
                        tolerance: 1e-4,
                    }),
                    ..base.clone()
                },
            ),
            (
                "stall.tolerance",
                SwarmSettings {
                    stall: Some(Stall {
                        iterations: 5,
                        tolerance: -1.0,
                    }),
                    ..base.clone()
                },
            ),
            (
                "chapter_stop",
                SwarmSettings {
                    chapter_stop: Some(f64::INFINITY),
                    ..base.clone()
                },
            ),
            (
                "variant.social",
                SwarmSettings {
                    variant: Variant::Custom {
                        inertia: 0.7,
                        cognitive: 1.5,
                        social: -1.0,
                    },
                    ..base.clone()
                },
            ),
            (
                "variant.start",
                SwarmSettings {
                    variant: Variant::LinearInertia {
                        start: -0.9,
                        end: 0.4,
                        cognitive: 2.0,
                        social: 2.0,
                    },
                    ..base.clone()
                },
            ),
            (
                "topology.neighbours",
                SwarmSettings {
                    topology: Topology::Ring { neighbours: 0 },
                    ..base.clone()
                },
            ),
            (
                "archive.capacity",
                SwarmSettings {
                    archive: Some(Archive {
                        capacity: 0,
                        separation: 0.3,
                    }),
                    ..base.clone()
                },
            ),
            (
                "archive.separation",
                SwarmSettings {
                    archive: Some(Archive {
                        capacity: 4,
                        separation: 1.5,
                    }),
                    ..base.clone()
                },
            ),
            (
                "velocity_clamp",
                SwarmSettings {
                    velocity_clamp: VelocityClamp::RangeFraction(0.0),
                    ..base.clone()
                },
            ),
        ];
        for (name, s) in &cases {
            let (ours, theirs) = verdicts(s);
            assert_eq!(ours, theirs, "{name}");
            // Each case but the default is refused, by the setting it breaks.
            match ours {
                None => assert_eq!(*name, "default"),
                Some((field, _)) => assert_eq!(field, *name),
            }
        }
    }

    #[test]
    fn the_refine_check_refuses_what_cmaes_refuses_in_the_same_words() {
        let base = task::default_refine();
        let cases = [
            ("default", base.clone()),
            (
                "evaluations",
                task::RefineSettings {
                    evaluations: 0,
                    ..base
                },
            ),
            (
                "sigma",
                task::RefineSettings {
                    sigma: 1.5,
                    ..base.clone()
                },
            ),
            (
                "population",
                task::RefineSettings {
                    population: Some(1),
                    ..base
                },
            ),
            (
                "tol_x",
                task::RefineSettings {
                    tol_x: -1.0,
                    ..base
                },
            ),
            (
                "tol_fun",
                task::RefineSettings {
                    tol_fun: f64::NAN,
                    ..base
                },
            ),
        ];
        for (name, s) in cases {
            let ours = s.validate().err().map(|e| match e {
                TaskError::Invalid { field, problem } => (field, problem),
                other => panic!("not an invalid field: {other}"),
            });
            let theirs = cmaes(&s).validate().err().map(|e| match e {
                ::cmaes::CmaesError::InvalidSetting { setting, problem } => {
                    (format!("refine.{setting}"), problem)
                }
                other => panic!("not a setting error: {other}"),
            });
            assert_eq!(ours, theirs, "{name}");
            match ours {
                None => assert_eq!(name, "default"),
                Some((field, _)) => assert_eq!(field, format!("refine.{name}")),
            }
        }
    }
}
