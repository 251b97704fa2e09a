//! `dustmd collide`.

use super::args::{dump_options, DetachArg, DumpFormatArg, LengthUnitArg};
use anyhow::{bail, Context};
use clap::ValueEnum;
use dustmd::aggregate;
use dustmd::channel::Channel;
use dustmd::contact::TnVariant;
use dustmd::experiment::collide::{
    self, ClosedForm, Family, ModelChoice, MonomerCollision, NormalLaw,
};
use dustmd::output;
use dustmd::output::aggregate_io;
use std::path::PathBuf;
use std::process::ExitCode;

/// Collide two silica monomers at a relative speed and report outcome and restitution.
///
/// The default time step is min(0.005 × fastest oscillation period, 0.005 × δ_c / v):
/// 200 steps per period of the stiffest spring, and a pair moves at most 0.5 % of the JKR
/// critical separation per step (for v = 0.1 m/s: 6.9e-12 s). The rebound error of
/// velocity Verlet is first order in dt at the break; use --dt to set it.
///
/// Thornton–Ning (physics.md §6): `--normal thornton-ning --yield-ratio 0.03` (or
/// `--yield-stress 1.06e9`) is the textbook model, whose e(v) has a closed form printed
/// next to the result; add `--tn-variant liggghts` for the LIGGGHTS 3.8 law (adhesive with
/// w = 2γ; `--surface-energy 0` removes adhesion). Its default dt uses the yield overlap
/// δ_y = a_y²/R in place of δ_c.
#[derive(Debug, clap::Args)]
pub struct CollideArgs {
    /// Relative speed v (m/s).
    #[arg(long, default_value_t = 0.1)]
    velocity: f64,
    /// Impact parameter b (m), 0 = head-on; b < 2r.
    #[arg(long, default_value_t = 0.0)]
    impact_parameter: f64,
    /// Contact model family.
    #[arg(long, value_enum, default_value_t = ModelArg::Jkr)]
    model: ModelArg,
    /// Normal force law (replaces the family's normal slot).
    #[arg(long, value_enum)]
    normal: Option<NormalArg>,
    /// JKR break rule [default: displacement for jkr and wada, force for lammps].
    #[arg(long, value_enum)]
    detach: Option<DetachArg>,
    /// Thornton–Ning variant [default: textbook].
    #[arg(long, value_enum)]
    tn_variant: Option<TnVariantArg>,
    /// Thornton–Ning yield radius over the monomer radius, a_y = ratio·r, 0 < ratio <= 1
    /// (LIGGGHTS coefficientYieldRatio; ratio 0.03 gives p_y = 1.06 GPa for silica).
    #[arg(long)]
    yield_ratio: Option<f64>,
    /// Thornton–Ning limiting contact pressure p_y (Pa), textbook variant only;
    /// a_y = πRp_y/(2E*).
    #[arg(long)]
    yield_stress: Option<f64>,
    /// Surface energy of ONE surface γ (J/m²) [default: silica 0.020]; JKR uses γ, the
    /// liggghts Thornton–Ning variant w = 2γ, the textbook variant and Hertz ignore it.
    #[arg(long)]
    surface_energy: Option<f64>,
    /// Normal damping: `none` or `viscoelastic:<T_vis seconds>` (η = 2 T_vis E*/ν²),
    /// e.g. viscoelastic:1.25e-11 [default: none, or the preset's].
    #[arg(long)]
    damping: Option<String>,
    /// Time step (s); default: see above.
    #[arg(long)]
    dt: Option<f64>,
    /// Initial surface gap (m) [default: 2e-11 for monomers, 1e-8 for aggregates (between
    /// the closest monomers)].
    #[arg(long)]
    gap: Option<f64>,
    /// Monomers only: a contact still alive this many normal periods after forming counts
    /// as stuck [default: 20].
    #[arg(long)]
    stick_periods: Option<f64>,
    /// Aggregates only: worker threads of the force pass (results are bit-identical for
    /// any value) [default: 1].
    #[arg(long)]
    threads: Option<usize>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Aggregate collision: projectile aggregate file (from `dustmd generate`); needs
    /// --target. The bodies collide along x in the centre-of-mass frame.
    #[arg(long, requires = "target")]
    projectile: Option<PathBuf>,
    /// Aggregate collision: target aggregate file.
    #[arg(long, requires = "projectile")]
    target: Option<PathBuf>,
    /// Aggregate collision: rotate both bodies uniformly at random (SO(3)) from this seed;
    /// without it the orientations of the files are kept.
    #[arg(long)]
    orientation_seed: Option<u64>,
    /// Aggregate collision: simulated time after first contact that counts as stuck (s)
    /// [default: derived from the bodies' size and v: 60 body crossing times + the time
    /// to open 10 nm at 5 % of v (see the README, "Stop rules")].
    #[arg(long)]
    time_cap: Option<f64>,
    /// Aggregate collision: write the dissipation channels over time to this CSV.
    #[arg(long)]
    channels: Option<PathBuf>,
    /// Write a trajectory (extended XYZ with cell, for OVITO, ASE, ParaView; or
    /// --dump-format lammps-dump) to this file.
    #[arg(long)]
    dump: Option<PathBuf>,
    /// Aggregate collision: steps between trajectory frames (>= 1) [default: 1000].
    #[arg(long)]
    dump_every: Option<u64>,
    /// Refuse (exit 2, nothing printed or written) a collision whose energy drift
    /// max |E(t) - E(0)| exceeds 1e-2 of its unit (E_break for monomers, K0 for
    /// aggregates); without it a warning goes to stderr.
    #[arg(long)]
    strict: bool,
    /// Trajectory format [default: xyz]; needs --dump.
    #[arg(long, value_enum, requires = "dump")]
    dump_format: Option<DumpFormatArg>,
    /// Length unit of the trajectory (positions, radius, cell) [default: m]; OVITO's
    /// cluster and coordination analysis need um. Needs --dump.
    #[arg(long, value_enum, requires = "dump")]
    length_unit: Option<LengthUnitArg>,
    /// Aggregate collision: number the monomers as given (input) or along a Morton curve
    /// (morton: neighbours near in memory, faster at large N; other round-off, so other bits
    /// than input). Trajectories keep the input's atom ids either way.
    #[arg(long, value_enum, default_value_t = OrderArg::Input)]
    order: OrderArg,
}

/// `--order` of `collide`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OrderArg {
    Input,
    Morton,
}

pub fn execute(args: CollideArgs) -> anyhow::Result<ExitCode> {
    let CollideArgs {
        velocity,
        impact_parameter,
        model: family,
        normal,
        detach,
        tn_variant,
        yield_ratio,
        yield_stress,
        surface_energy,
        damping,
        dt,
        gap,
        stick_periods,
        threads,
        json,
        projectile,
        target,
        orientation_seed,
        time_cap,
        channels,
        dump,
        dump_every,
        strict,
        dump_format,
        length_unit,
        order,
    } = args;
    let aggregate_mode = projectile.is_some();
    let (mode, other) = if aggregate_mode {
        (
            "an aggregate collision (--projectile/--target)",
            "monomer pairs",
        )
    } else {
        (
            "a monomer pair",
            "aggregate collisions (--projectile/--target)",
        )
    };
    let only_other: &[(&str, bool)] = if aggregate_mode {
        &[("--stick-periods", stick_periods.is_some())]
    } else {
        &[
            ("--orientation-seed", orientation_seed.is_some()),
            ("--time-cap", time_cap.is_some()),
            ("--channels", channels.is_some()),
            ("--dump", dump.is_some()),
            ("--dump-every", dump_every.is_some()),
            ("--threads", threads.is_some()),
        ]
    };
    if let Some((flag, _)) = only_other.iter().find(|f| f.1) {
        bail!("{flag} applies to {other} only; this is {mode}");
    }
    if dump_every.is_some() && dump.is_none() {
        bail!("--dump-every needs --dump FILE");
    }
    if dump_every == Some(0) {
        bail!("--dump-every 0: the steps between frames must be >= 1");
    }
    if let Some(n) = threads {
        dustmd::engine::simulation::check_threads("--threads", n)?;
    }
    if let Some(g) = gap {
        if !(g.is_finite() && g >= 0.0) {
            bail!("--gap {g:e}: the initial surface gap must be >= 0 m (finite)");
        }
    }
    let dump_every = dump_every.unwrap_or(1000);
    let family = match family {
        ModelArg::Jkr => Family::Jkr,
        ModelArg::Wada => Family::Wada,
        ModelArg::Lammps => Family::Lammps,
    };
    let (material, model) = ModelChoice {
        family,
        normal: normal.map(|n| match n {
            NormalArg::Jkr => NormalLaw::Jkr,
            NormalArg::Hertz => NormalLaw::Hertz,
            NormalArg::ThorntonNing => NormalLaw::ThorntonNing,
        }),
        detach: detach.map(DetachArg::detach),
        tn_variant: tn_variant.map(|v| match v {
            TnVariantArg::Textbook => TnVariant::Textbook,
            TnVariantArg::Liggghts => TnVariant::Liggghts,
        }),
        yield_ratio,
        yield_stress,
        surface_energy,
        damping,
    }
    .resolve()?;
    if let (Some(pa), Some(ta)) = (&projectile, &target) {
        let load = |p: &PathBuf| {
            aggregate_io::load(p).with_context(|| format!("reading aggregate {}", p.display()))
        };
        let (a, b) = (load(pa)?, load(ta)?);
        let rot = |which: u64| match orientation_seed {
            Some(s) => aggregate::SeededRng::new(s.wrapping_mul(2).wrapping_add(which)).rotation(),
            None => nalgebra::UnitQuaternion::identity(),
        };
        let sys_dt = dt.unwrap_or_else(|| {
            dustmd::experiment::aggregate_collision::default_dt(&material, &model, velocity)
        });
        let derived = dustmd::experiment::aggregate_collision::stop_times(
            &material,
            &model,
            &a.positions,
            &b.positions,
            velocity,
        );
        let c = dustmd::experiment::aggregate_collision::AggregateCollision {
            material,
            model,
            projectile: a.positions,
            target: b.positions,
            orientation_projectile: rot(0),
            orientation_target: rot(1),
            velocity,
            impact_parameter,
            dt: sys_dt,
            gap: gap.unwrap_or(1e-8),
            time_cap: time_cap.unwrap_or(derived.time_cap),
            hold_steps: 1000,
            settle_time: derived.settle_time,
            thresholds: Default::default(),
            record_every: if channels.is_some() { 200 } else { 0 },
            parallel: threads.unwrap_or(1) > 1,
            dump: dump.clone().map(|path| output::dump::DumpTarget {
                path,
                every: dump_every,
                options: dump_options(dump_format, length_unit),
            }),
            order: match order {
                OrderArg::Input => dustmd::engine::system::ParticleOrder::Input,
                OrderArg::Morton => dustmd::engine::system::ParticleOrder::Morton,
            },
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(1))
            .build()
            .context("building the thread pool")?;
        let mut meter = dustmd::output::progress::Meter::new("collide");
        let r = pool.install(|| {
            dustmd::experiment::aggregate_collision::run_observed(&c, None, strict, &mut |p| {
                meter.update(
                    p.step,
                    p.cap_step,
                    &format!(
                        "t = {:.3e} s, {} contacts{}",
                        p.time,
                        p.contacts,
                        if p.touched { "" } else { ", approaching" }
                    ),
                )
            })
        })?;
        meter.finish();
        if let Some(w) = r.energy_drift.warning("the aggregate collision") {
            eprintln!("{w}");
        }
        if let Some(f) = &channels {
            output::write_csv(f, &r.channels)?;
        }
        if json {
            print!("{}", output::json_text(&r)?);
        } else {
            println!(
                "outcome            {} (stopped by {}, time cap {:.2e} s)",
                r.outcome, r.stopped_by, r.time_cap
            );
            println!(
                "bodies             {} + {} monomers, fragments {:?}",
                r.n_projectile,
                r.n_target,
                &r.fragment_sizes[..r.fragment_sizes.len().min(5)]
            );
            println!(
                "v_in, b            {:.4e} m/s, {:.3e} m",
                r.v_in, r.impact_parameter
            );
            println!("e (with rotation)  {:.5}", r.e);
            println!("e_v                {:.5}", r.e_v);
            println!(
                "dt, steps, time    {:.3e} s, {}, {:.4e} s",
                r.dt, r.steps, r.time
            );
            let d = r.dissipated;
            println!(
                "dissipated (J)     hysteresis {:.3e}, damping {:.3e}, sliding {:.3e}, rolling {:.3e}, twisting {:.3e}",
                d[Channel::Hysteresis], d[Channel::Damping], d[Channel::Sliding], d[Channel::Rolling], d[Channel::Twisting]
            );
            println!(
                "energy budget      K0 = {:.4e} J, max |E(t)-E(0)| {:.2e} K0, final {:.2e} K0; wall {:.1} s",
                r.initial_kinetic_energy,
                r.energy_drift.max_abs,
                r.energy_drift.final_drift,
                r.wall_time_s
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let c = MonomerCollision {
        material,
        model,
        velocity,
        impact_parameter,
        dt,
        gap: gap.unwrap_or(2e-11),
        stick_periods: stick_periods.unwrap_or(20.0),
    };
    let r = collide::collide(&c)?;
    r.energy_drift.check("the monomer collision", strict)?;
    if let Some(w) = r.energy_drift.warning("the monomer collision") {
        eprintln!("{w}");
    }
    if json {
        print!("{}", output::json_text(&r)?);
    } else {
        println!("outcome            {}", r.outcome);
        println!("v_in               {:.6e} m/s", r.v_in);
        println!("v_out              {:.6e} m/s", r.v_out);
        println!("e (with rotation)  {:.6}", r.e);
        println!("e_v                {:.6}", r.e_v);
        println!("max tensile force  {:.6e} N", r.max_tensile_force);
        println!("max overlap        {:.4e} m", r.max_overlap);
        println!(
            "contact time       {:.4e} s (stick cap {:.3e} s)",
            r.contact_time, r.time_cap
        );
        println!("dt, steps          {:.3e} s, {}", r.dt, r.steps);
        let d = r.dissipated;
        println!(
            "dissipated         hysteresis {:.4e} J, damping {:.4e} J, sliding {:.4e} J, rolling {:.4e} J, twisting {:.4e} J, stiffness change {:.4e} J",
            d[Channel::Hysteresis], d[Channel::Damping], d[Channel::Sliding], d[Channel::Rolling], d[Channel::Twisting], d[Channel::StiffnessChange]
        );
        let d = &r.energy_drift;
        println!(
            "energy drift       max |E(t)-E(0)| {:.3e} {u}, final {:.3e} {u}, slope {:.3e} {u}",
            d.max_abs,
            d.final_drift,
            d.slope,
            u = d.unit
        );
        match collide::closed_form(&c, family) {
            Some(ClosedForm::ThorntonNing {
                variant,
                yield_stress,
                yield_radius,
                work_of_adhesion,
                restitution,
            }) => {
                println!(
                    "thornton-ning      {}: p_y = {yield_stress:.4e} Pa, a_y = {yield_radius:.4e} m, w = {work_of_adhesion:.3e} J/m^2",
                    variant.name(),
                );
                if let Some((vy, e)) = restitution {
                    println!(
                        "closed form        v_y = {vy:.6} m/s, e(v) (Thornton & Ning 1998) = {e:.6}"
                    );
                }
            }
            Some(ClosedForm::JkrSticking { detach, v_stick, e }) => println!(
                "closed form        v_stick = {v_stick:.6} m/s ({}), e = sqrt(1 - (v_stick/v)^2) = {e:.6}",
                detach.name()
            ),
            None => {}
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Contact model family of `collide`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum ModelArg {
    /// JKR normal force only (detach and damping from the flags)
    Jkr,
    /// preset seizinger_silicate: JKR (displacement), Wada sliding/rolling/twisting with
    /// m_s = 2.5, m_r = 8, m_t = 1, viscoelastic damping T_vis = 1.25e-11 s
    Wada,
    /// preset lammps_silica: JKR (force), mindlin (mu_s = 0.5), rolling sds (k = 4F_c/R,
    /// mu = 2 xi_crit/R), twisting marshall, no damping — what `pair_style granular` runs
    Lammps,
}

/// Normal force law of `collide`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NormalArg {
    /// JKR adhesion (Wada et al. 2007 form), break rule from --detach
    Jkr,
    /// Hertz, no adhesion
    Hertz,
    /// Thornton–Ning elastic–perfectly-plastic; needs --yield-ratio or --yield-stress
    ThorntonNing,
}

/// Thornton–Ning implementation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TnVariantArg {
    /// Thornton & Ning (1998): no adhesion, Hertz unloading with R_p = 4E*a_max³/(3F_max);
    /// e(v) has a closed form
    Textbook,
    /// exactly what LIGGGHTS 3.8 `model thornton_ning` computes: incremental, adhesive with
    /// w = 2γ, a_y = ratio·r_i, no normal damping
    Liggghts,
}
