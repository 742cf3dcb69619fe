//! Checks the firmware's f32 torques against the host's f32 results for the same steps.
//!
//! Both are the same Rust code in IEEE single precision, compiled for two targets. Rust never
//! contracts `a * b + c` into a fused multiply-add and uses no target libm on the servo path
//! (sin/cos are zerog's own kernel, sqrt is correctly rounded everywhere), so the results are
//! expected to be bit-identical, and the check reports how many are. It still accepts, per
//! joint, twice the largest error the host's f32 run makes against its f64 run: a legitimate
//! difference (a fused multiply-add the compiler chose, a libm with other last-bit rounding)
//! is another rounding of the same expression, whose error against the exact value is of the
//! size the f64 run measures for the host's rounding; two such errors differ by at most their
//! sum. A real fault (a wrong constant, joint order or struct layout) is orders of magnitude
//! larger. Statuses and masks must agree exactly.

use crate::runs::{Kind, Line, run};
use crate::sequence::{DOF, Sequence};
use zerog_controllers::GravityMode;

struct FirmwareLine {
    step: usize,
    status: u32,
    saturated: u32,
    rate_limited: u32,
    fault_joint: u32,
    torque: [f32; DOF],
}

fn parse(text: &str) -> Result<Vec<FirmwareLine>, String> {
    let mut lines = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("vs f32 ")) {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 7 + DOF {
            return Err(format!("firmware line with {} fields: {line:?}", f.len()));
        }
        let int = |s: &str, radix| u32::from_str_radix(s, radix).map_err(|e| format!("{s:?}: {e}"));
        let mut torque = [0.0; DOF];
        for i in 0..DOF {
            torque[i] = f32::from_bits(int(f[7 + i], 16)?);
        }
        lines.push(FirmwareLine {
            step: int(f[2], 10)? as usize,
            status: int(f[3], 10)?,
            saturated: int(f[4], 16)?,
            rate_limited: int(f[5], 16)?,
            fault_joint: int(f[6], 16)?,
            torque,
        });
    }
    Ok(lines)
}

/// Distance in units in the last place (adjacent floats are 1 apart).
fn ulps(a: f32, b: f32) -> u64 {
    let key = |x: f32| {
        let bits = x.to_bits() as i64;
        if bits < 0x8000_0000 {
            bits
        } else {
            0x8000_0000 - bits
        }
    };
    (key(a) - key(b)).unsigned_abs()
}

/// `Ok(summary)` if every firmware step matches, else `Err(report)`.
pub fn compare(seq: &Sequence, firmware_output: &str) -> Result<String, String> {
    let host32: Vec<Line<f32>> = run(seq, Kind::Vs, GravityMode::Ground)?;
    let host64: Vec<Line<f64>> = run(seq, Kind::Vs, GravityMode::Ground)?;
    let firmware = parse(firmware_output)?;
    if firmware.len() != host32.len() {
        return Err(format!(
            "the firmware printed {} VS steps, the sequence has {}",
            firmware.len(),
            host32.len()
        ));
    }
    // The host's own f32 rounding error, per joint, over the steps where a torque was
    // computed (fault steps hold a torque and carry no new rounding).
    let mut rounding = [0.0f64; DOF];
    for (h32, h64) in host32.iter().zip(&host64) {
        for i in 0..DOF {
            rounding[i] = rounding[i].max((h32.torque[i] as f64 - h64.torque[i]).abs());
        }
    }
    let tolerance: [f64; DOF] = core::array::from_fn(|i| 2.0 * rounding[i]);
    let (mut passed, mut failed, mut identical) = (0, 0, 0);
    let (mut worst_abs, mut worst_ulps) = ([0.0f64; DOF], 0u64);
    let mut problems = String::new();
    for (k, (fw, host)) in firmware.iter().zip(&host32).enumerate() {
        let mut ok = fw.step == k
            && fw.status == host.status as u32
            && fw.saturated == host.report.saturated
            && fw.rate_limited == host.report.rate_limited
            && fw.fault_joint == host.report.fault_joint;
        let mut same_bits = true;
        for i in 0..DOF {
            let d = (fw.torque[i] as f64 - host.torque[i] as f64).abs();
            worst_abs[i] = worst_abs[i].max(d);
            worst_ulps = worst_ulps.max(ulps(fw.torque[i], host.torque[i]));
            same_bits &= fw.torque[i].to_bits() == host.torque[i].to_bits();
            ok &= d <= tolerance[i];
        }
        identical += usize::from(same_bits);
        if ok {
            passed += 1;
        } else {
            failed += 1;
            if failed <= 5 {
                problems.push_str(&format!(
                    "step {k}: firmware status {} torque {:?}, host status {} torque {:?}\n",
                    fw.status, fw.torque, host.status as u32, host.torque
                ));
            }
        }
    }
    let summary = format!(
        "{identical} of {} steps bit-identical; largest |Δτ| per joint [N m] {:?} (largest {} ulp); \
         tolerance (2 × host f32-vs-f64 error) {:?}\nfirmware vs host f32: {passed} passed, {failed} failed",
        firmware.len(),
        worst_abs.map(|x| x as f32),
        worst_ulps,
        tolerance.map(|x| x as f32)
    );
    if failed == 0 {
        Ok(summary)
    } else {
        Err(format!("{problems}{summary}"))
    }
}
