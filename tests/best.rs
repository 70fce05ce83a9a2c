//! The fastest motion that settles (`flatarm::experiments::best`), judged independently: the chosen motion's
//! torques sampled as `plan --csv` writes them, replayed through the numeric Newton-Euler model
//! of arms whose stiffness is spread over the whole band, with its peaks taken from dense
//! samples; one case each where the torque limit, the deflection range and the robustness
//! decide; and the requirements that cannot be met.

use flatarm::experiments::best::{self, BestError, Bound, Requirement};
use flatarm::experiments::job::Job;
use flatarm::experiments::sweep::no_progress;
use flatarm::motion::laws::{self, Law, Mode};
use flatarm::motion::simulate::{AfterEnd, SampledProfile};
use flatarm::{FlatRobot, MotorLimit, Settle, Uncertainty};

mod common;

mod robots {
    flatarm::flat_robot!("robots/2dof.yaml");
}
use robots::Paper2dof;

/// 0 -> 180 deg, the paper's motion (its time is chosen).
fn job() -> Job {
    Job::new(
        vec![0.0, 0.0],
        vec![std::f64::consts::PI, 0.0],
        0.6,
        Law::Exact,
    )
}

fn requirement(k: f64, limits: MotorLimit, range: Option<f64>) -> Requirement {
    Requirement {
        limits: vec![limits],
        max_deflection: vec![range.map(f64::to_radians)],
        uncertainty: vec![Uncertainty {
            stiffness: k,
            damping: 0.0,
        }],
        settle: Settle::Passive(0.1f64.to_radians()),
        mode: Mode::Torque,
    }
}

const MOTOR: MotorLimit = MotorLimit {
    max_torque: Some(0.15),
    max_speed: Some(30.0),
};

/// The largest `|q_2|` after the profile ends, on the Newton-Euler model of the arm with
/// stiffness `k (1 + e)`, replaying the torques sampled at `rate`.
fn replayed_residual(job: &Job, rate: f64, e: f64) -> f64 {
    let motion = job.motion(&Paper2dof).unwrap();
    let profile = motion.sample(rate).unwrap();
    let input = SampledProfile::from_samples(profile.dt, &profile.tau, AfterEnd::Hold).unwrap();
    let end = *profile.t.last().unwrap();
    let traj = common::replay(&Paper2dof.spec(), e, &input, &job.start, end);
    common::largest_after(&traj, end, 1)
}

#[test]
fn the_choice_settles_every_stiffness_of_the_band_within_the_limits() {
    let choice = best::choose(
        &Paper2dof,
        &job(),
        &requirement(0.10, MOTOR, None),
        &no_progress,
    )
    .unwrap();
    for c in &choice.candidates {
        eprintln!(
            "{}: limits {} deflection {} robust {} tf {:?} screened {:?} confirmed {:?}",
            c.law, c.limits, c.deflection, c.robustness, c.tf, c.screened, c.confirmed
        );
    }
    let best = choice.best();
    let tf = best.tf.unwrap();
    eprintln!("chosen {} at {tf}", best.law);
    assert!(tf <= 1.07, "{tf}");
    // The profile as `plan --csv` writes it, at its default rate.
    let motion = choice.job.motion(&Paper2dof).unwrap();
    let rate = laws::default_rate(&motion).unwrap().rate;
    let profile = motion.sample(rate).unwrap();
    let peak = profile.tau.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
    assert!(peak <= 0.15, "{peak}");
    for i in 0..=10 {
        let e = -0.1 + 0.02 * i as f64;
        let r = replayed_residual(&choice.job, rate, e).to_degrees();
        eprintln!("k error {e:+.2}: {r:.4} deg");
        assert!(r <= 0.1, "k error {e}: {r} deg");
    }
    // Beyond the minimum degree: the optimised continuous torque is faster still, within 5 %
    // of the limit of any torque shape (0.985 s, computed independently).
    #[cfg(feature = "optimise")]
    {
        let o = choice
            .optimised
            .as_ref()
            .expect("the 2-DOF's tail is linear");
        eprintln!("optimised: {:.4} s", o.command.tf);
        assert!(
            o.command.tf < tf && o.command.tf <= 1.034,
            "{}",
            o.command.tf
        );
        assert!(o.confirmed.residual <= 0.1f64.to_radians());
    }
}

#[test]
fn the_torque_limit_decides_when_k_is_known() {
    let limits = MotorLimit {
        max_torque: Some(0.05),
        max_speed: None,
    };
    let choice = best::choose(
        &Paper2dof,
        &job(),
        &requirement(0.0, limits, None),
        &no_progress,
    )
    .unwrap();
    let best = choice.best();
    assert_eq!(best.law, Law::Exact);
    let t_lim = best.limits.time().unwrap();
    let tf = best.tf.unwrap();
    assert!((tf / t_lim - 1.0).abs() < 2e-3, "{tf} against {t_lim}");
    // Dense samples: the torque touches the limit at the chosen time.
    let motion = choice.job.motion(&Paper2dof).unwrap();
    let peak = (0..=20_000)
        .map(|i| motion.torques(tf * i as f64 / 20_000.0)[0].abs())
        .fold(0.0, f64::max);
    assert!(peak <= 0.05 * (1.0 + 1e-9) && peak > 0.05 * 0.995, "{peak}");
}

#[test]
fn the_spring_range_decides_when_it_is_short() {
    let limits = MotorLimit::NONE;
    let choice = best::choose(
        &Paper2dof,
        &job(),
        &requirement(0.0, limits, Some(20.0)),
        &no_progress,
    )
    .unwrap();
    let best = choice.best();
    let tf = best.tf.unwrap();
    assert!((tf / best.deflection.time().unwrap() - 1.0).abs() < 2e-3);
    let motion = choice.job.motion(&Paper2dof).unwrap();
    let deflection = (0..=20_000)
        .map(|i| motion.joint_state(tf * i as f64 / 20_000.0).q[1].abs())
        .fold(0.0, f64::max)
        .to_degrees();
    assert!(deflection <= 20.0 && deflection > 19.9, "{deflection}");
}

#[test]
fn robustness_decides_with_a_wide_band() {
    let choice = best::choose(
        &Paper2dof,
        &job(),
        &requirement(0.2, MotorLimit::NONE, None),
        &no_progress,
    )
    .unwrap();
    let best = choice.best();
    let tf = best.tf.unwrap();
    assert!(tf >= best.robustness.time().unwrap());
    assert!(best.confirmed.unwrap().residual <= 0.1f64.to_radians());
}

#[test]
fn impossible_requirements_say_what_cannot_be_met() {
    let zero = Requirement {
        settle: Settle::Passive(0.0),
        ..requirement(0.1, MOTOR, None)
    };
    let e = best::choose(&Paper2dof, &job(), &zero, &no_progress).unwrap_err();
    assert!(matches!(e, BestError::Param(_)), "{e}");
    assert!(e.to_string().contains("settle residual"), "{e}");
    let all = requirement(1.0, MOTOR, None);
    let e = best::choose(&Paper2dof, &job(), &all, &no_progress).unwrap_err();
    assert!(e.to_string().contains("stiffness uncertainty"), "{e}");
    let tiny = requirement(0.0, MOTOR, Some(1e-7));
    match best::choose(&Paper2dof, &job(), &tiny, &no_progress).unwrap_err() {
        BestError::CannotMeet {
            reasons,
            candidates,
            ..
        } => {
            assert!(reasons.contains("deflection range"), "{reasons}");
            assert!(
                candidates
                    .iter()
                    .all(|c| matches!(c.deflection, Bound::Never(_)))
            );
        }
        other => panic!("{other}"),
    }
}

/// The goal beyond the minimum degree: in every column of the race, the optimised continuous
/// torque that `--time best` plans is within 5 % of the limit of any torque shape, as an
/// independent linear program computed it (0.873, 0.985 and 1.197 s at +-5, 10 and 20 %).
#[cfg(feature = "optimise")]
#[test]
fn the_optimised_torque_is_within_five_percent_of_the_limit() {
    for (band, limit) in [(0.05, 0.873), (0.10, 0.985), (0.20, 1.197)] {
        let choice = best::choose(
            &Paper2dof,
            &job(),
            &requirement(band, MOTOR, None),
            &no_progress,
        )
        .unwrap();
        let o = choice
            .optimised
            .as_ref()
            .expect("the 2-DOF's tail is linear");
        eprintln!(
            "+-{band}: optimised {:.4} s, {:.3} times the limit; law {:.4} s",
            o.command.tf,
            o.command.tf / limit,
            choice.best().tf.unwrap()
        );
        assert!(o.command.tf <= 1.05 * limit, "+-{band}: {}", o.command.tf);
        assert!(o.confirmed.residual <= 0.1f64.to_radians());
    }
}
