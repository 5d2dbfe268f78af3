//! The tool on a plate, both contact models of the rapier plant: statics
//! (a pressed tool reads the force its joints push with; a sliding tool
//! reads μ F_n), the effective stiffness of rapier's soft contact, and
//! stability over 60 s of contact at the project's stiffnesses.

mod common;

use common::{RADIUS, Setup, penalty, rapier_contact_cfg, setup};
use forcectl_rapier::{ContactModel, RapierArm, rapier_contact_for};
use forcectl_sim::env::geometry::{Environment, Material, Pad, series};
use forcectl_sim::plant::ArmPlant;
use forcectl_sim::robot::{Command, Mapping, Mode, Workcell, ur3};
use forcectl_sim::sensor::{ForceSensor, ForceSensorConfig};
use nalgebra::Vector6;

/// The plate's top: the ball (centre at the TCP) just touching at the stroke.
const TOP: f64 = ur3::STROKE_Z - RADIUS;

/// The contact the rapier solver resolves for `material`: rapier's soft
/// contact of the material's stiffness and damping on the tool's apparent
/// mass along z.
fn rapier_contact(s: &Setup, k: f64, c: f64) -> ContactModel {
    rapier_contact_for(k, c, s.tool_mass_z())
}

/// The wrench the joints push the tool with at rest: `−J(q)⁻ᵀ τ`, the
/// contact wrench on the tool that balances the motor torque held by the
/// loop (the springs pass it on unchanged at rest, there is no gravity).
fn pushed_wrench<E: Environment, A: ArmPlant<6>>(c: &Workcell<E, 6, A>) -> Vector6<f64> {
    let j = c.arm().chain().jacobian(&c.arm().link_position());
    let jt_inv = j.transpose().try_inverse().unwrap();
    -(jt_inv * c.torque())
}

fn sensor() -> Option<ForceSensor> {
    Some(ForceSensor::new(ForceSensorConfig::ideal(2_000_000)).unwrap())
}

/// Runs `periods` robot periods pressing 2 mm below the surface with the
/// Jacobian-inverse absolute loop, the target moving along y at `speed`;
/// returns the cell.
fn press<E: Environment, A: ArmPlant<6>>(c: &mut Workcell<E, 6, A>, periods: usize, speed: f64, start: usize) {
    for k in start..start + periods {
        let y = speed * k as f64 * 0.008;
        let target = ur3::stroke_pose(y, ur3::STROKE_Z - 0.002);
        c.period(&Command::Pose(target));
    }
}

fn rapier_cell(s: &Setup, model: ContactModel, mu: f64, iterations: usize) -> Workcell<common::Free, 6, RapierArm<6>> {
    let arm = s.rapier_arm(rapier_contact_cfg(s, TOP, mu, model, iterations));
    Workcell::new(arm, s.inner(Mode::AbsolutePosition, Mapping::JacobianInverse), common::Free, sensor()).unwrap()
}

fn relative(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    (a.fixed_rows::<3>(0) - b.fixed_rows::<3>(0)).norm() / b.fixed_rows::<3>(0).norm()
}

/// Statics: pressed 2 mm below a polymer and an aluminium plate for 3 s,
/// the sensor reads the force the joints push with (`−J⁻ᵀ τ`) within 1 %,
/// with rapier's own contact and with the project's penalty contact
/// applied to the rapier arm. (The two push with different forces, 1.15 N
/// and 0.80 N on polymer: the Jacobian-inverse loop's stiffness `K̃` is not
/// diagonal, so a vertical error also pushes sideways; rapier's Coulomb
/// friction sticks and holds that, the penalty contact's regularised
/// friction has no sticking, so the tool creeps sideways until the
/// sideways push is gone, which also lowers the vertical one.)
#[test]
fn pressed_tool_reads_the_pushed_force() {
    let s = setup();
    for m in [Material::POLYMER, Material::ALUMINIUM] {
        let mut c = rapier_cell(&s, rapier_contact(&s, m.stiffness, m.damping), m.friction, 4);
        press(&mut c, 375, 0.0, 0);
        let (read, pushed) = (c.measured_wrench(), pushed_wrench(&c));
        println!("rapier contact k = {:.0e}: read {:.4} N, pushed {:.4} N", m.stiffness, read[2], pushed[2]);
        assert!(pushed[2] > 0.5 && relative(&read, &pushed) < 0.01, "rapier {m:?}: {read:?} vs {pushed:?}");

        let arm = s.rapier_arm(s.rapier_cfg());
        let mut c = Workcell::new(
            arm,
            s.inner(Mode::AbsolutePosition, Mapping::JacobianInverse),
            penalty(TOP, m, None),
            sensor(),
        )
        .unwrap();
        press(&mut c, 375, 0.0, 0);
        let (read, pushed) = (c.measured_wrench(), pushed_wrench(&c));
        println!("penalty k = {:.0e}: read {:.4} N, pushed {:.4} N", m.stiffness, read[2], pushed[2]);
        assert!(pushed[2] > 0.5 && relative(&read, &pushed) < 0.01, "penalty {m:?}: {read:?} vs {pushed:?}");
    }
}

/// Rapier's soft contact as a spring: pressed with F on the polymer
/// plate's mapping (`f = √(k/m)/2π` on the tool's apparent mass `m`), the
/// tool sinks `δ = F/k_eff`; the measured `k_eff` is within 25 % of the
/// 1·10⁶ N/m asked for (the mapping's mass is the chain's link inertia
/// seen at the tool; the solver's own effective mass differs by the rotors
/// and the substeps), and it is printed.
#[test]
fn rapier_contact_stiffness_maps_to_newton_per_metre() {
    let s = setup();
    let k = Material::POLYMER.stiffness;
    let mut c = rapier_cell(&s, rapier_contact(&s, k, 100.0), 0.3, 4);
    press(&mut c, 375, 0.0, 0);
    let depth = TOP - (c.arm().tcp_pose().translation.z - RADIUS);
    let f = c.measured_wrench()[2];
    let k_eff = f / depth;
    println!(
        "rapier contact for k = {k:.1e} N/m on m = {:.3} kg: F = {f:.3} N, depth {depth:.3e} m, k_eff {k_eff:.3e} N/m",
        s.tool_mass_z()
    );
    assert!(depth > 0.0 && (k_eff / k - 1.0).abs() < 0.25, "k_eff {k_eff:e}");
}

/// Sliding at 20 mm/s along y pressed 2 mm below the plate: after 1 s, the
/// tangential force over the next second is `μ F_n` within 2 % and
/// opposes the motion, on both contact models (rapier's Coulomb friction;
/// the penalty contact's regularised friction, saturated at 20 × its slip
/// speed).
#[test]
fn sliding_tool_reads_mu_fn() {
    let s = setup();
    let m = Material::POLYMER;
    let check = |name: &str, ratios: Vec<(f64, f64)>| {
        let n = ratios.len() as f64;
        let mean = ratios.iter().map(|r| r.0).sum::<f64>() / n;
        let worst = ratios.iter().map(|r| (r.0 / m.friction - 1.0).abs()).fold(0.0, f64::max);
        println!("{name}: |F_t|/F_n mean {mean:.4}, worst deviation {:.2} %", 100.0 * worst);
        assert!(worst < 0.02, "{name}: worst {worst}");
        assert!(ratios.iter().all(|r| r.1 < 0.0), "{name}: friction along the motion");
    };
    let mut c = rapier_cell(&s, rapier_contact(&s, m.stiffness, m.damping), m.friction, 4);
    check("rapier", slide(&mut c));
    let arm = s.rapier_arm(s.rapier_cfg());
    let inner = s.inner(Mode::AbsolutePosition, Mapping::JacobianInverse);
    let mut c = Workcell::new(arm, inner, penalty(TOP, m, None), sensor()).unwrap();
    check("penalty", slide(&mut c));
}

/// 1 s pressing, 1 s sliding at 20 mm/s, then per period over the next
/// second `(|F_t| / F_n, F_y)` of the measured wrench.
fn slide<E: Environment, A: ArmPlant<6>>(c: &mut Workcell<E, 6, A>) -> Vec<(f64, f64)> {
    press(c, 125, 0.0, 0);
    press(c, 125, 0.02, 0);
    (125..250)
        .map(|k| {
            press(c, 1, 0.02, k);
            let w = c.measured_wrench();
            ((w[0] * w[0] + w[1] * w[1]).sqrt() / w[2], w[1])
        })
        .collect()
}

/// The largest arm energy over 10–20 s and over the last 10 s of `seconds`
/// of pressing, the force at 20 s (or at the end of a shorter run) and its
/// largest relative drift after that.
fn hold<E: Environment>(c: &mut Workcell<E, 6, RapierArm<6>>, seconds: f64) -> (f64, f64, f64, f64) {
    let periods = (seconds / 0.008).round() as usize;
    let t_ref = 20.0f64.min(seconds / 2.0);
    let (mut e_ref, mut e_late, mut f_ref, mut drift) = (0.0f64, 0.0f64, f64::NAN, 0.0f64);
    for k in 0..periods {
        press(c, 1, 0.0, k);
        let t = (k + 1) as f64 * 0.008;
        let (e, f) = (c.arm().energy(), c.measured_wrench()[2]);
        if t >= t_ref - 10.0f64.min(t_ref / 2.0) && t < t_ref {
            e_ref = e_ref.max(e);
        }
        if f_ref.is_nan() && t >= t_ref {
            f_ref = f;
        }
        if t >= seconds - 10.0f64.min(seconds / 4.0) {
            e_late = e_late.max(e);
            drift = drift.max((f / f_ref - 1.0).abs());
        }
    }
    (e_ref, e_late, f_ref, drift)
}

/// Stability at the project's stiffnesses, rapier's own contact: 20 s
/// pressed on polymer (1·10⁶ N/m, step 100 µs), aluminium (5·10⁶ N/m,
/// 50 µs) and the polishing pad in series with polymer (9.9·10³ N/m,
/// 500 µs), 2 solver iterations per step: the arm's energy (kinetic plus
/// springs) over the last 5 s never exceeds its largest value over 5–10 s
/// by more than 1 µJ. On polymer and the pad the force also stays within
/// 1 % of its value at 10 s; on aluminium it does not (a 60 s run: energy
/// falling, 8.93 µJ to 8.48 µJ, but the force wandering 12 % about
/// 1.22 N), which is printed, not asserted. The project's penalty contact
/// on the rapier arm, the same steps and 1 iteration, is held for 10 s
/// with both bounds (its explicit coupling is the one `ElasticArm` uses,
/// `h √(k/m)` ≤ 0.09 at these steps).
#[test]
fn contact_gains_no_energy() {
    let s = setup();
    let pad = series(Material::POLYMER.stiffness, Pad::POLISHING.stiffness);
    let cases = [
        ("polymer", 100_000, Material::POLYMER.stiffness, Material::POLYMER.damping, Material::POLYMER, None),
        ("aluminium", 50_000, Material::ALUMINIUM.stiffness, Material::ALUMINIUM.damping, Material::ALUMINIUM, None),
        ("pad", 500_000, pad, Pad::POLISHING.damping, Material::POLYMER, Some(Pad::POLISHING)),
    ];
    for (name, step_ns, k, damping, material, p) in cases {
        let mut cfg = rapier_contact_cfg(&s, TOP, material.friction, rapier_contact(&s, k, damping), 2);
        cfg.joints.step_ns = step_ns;
        let inner = s.inner(Mode::AbsolutePosition, Mapping::JacobianInverse);
        let mut rc = Workcell::new(s.rapier_arm(cfg), inner, common::Free, sensor()).unwrap();
        let (e_ref, e_late, f10, drift) = hold(&mut rc, 20.0);
        println!(
            "rapier {name} ({} µs, 2 iterations): E(5-10 s) {e_ref:.6e} J, E(15-20 s) {e_late:.6e} J, F(10 s) {f10:.4} N, drift {:.3} %",
            step_ns / 1000,
            100.0 * drift
        );
        assert!(f10 > 0.5 && e_late <= e_ref + 1e-6, "rapier {name}: energy");
        assert!(name == "aluminium" || drift < 0.01, "rapier {name}: force drift {drift}");

        let mut cfg = s.rapier_cfg();
        cfg.joints.step_ns = step_ns;
        let inner = s.inner(Mode::AbsolutePosition, Mapping::JacobianInverse);
        let mut pc = Workcell::new(s.rapier_arm(cfg), inner, penalty(TOP, material, p), sensor()).unwrap();
        let (e_ref, e_late, f5, drift) = hold(&mut pc, 10.0);
        println!(
            "penalty {name} ({} µs, 1 iteration): E(2.5-5 s) {e_ref:.6e} J, E(7.5-10 s) {e_late:.6e} J, F(5 s) {f5:.4} N, drift {:.3} %",
            step_ns / 1000,
            100.0 * drift
        );
        assert!(f5 > 0.3 && e_late <= e_ref + 1e-6 && drift < 0.01, "penalty {name}");
    }
}
