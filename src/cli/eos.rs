//! `shatter eos`: one state of a material's equation of state.

use crate::{InputError, emit};
use anyhow::Context as _;
use shatter::material::Material;
use shatter::quote::Num;

/// `shatter eos`: one state of a material.
#[derive(clap::Args)]
pub(crate) struct EosArgs {
    /// Built-in material (basalt, ice) or a material file.
    material: String,
    /// Density [kg/m^3] (also `--rho`).
    #[arg(long = "rho-kgm3", alias = "rho", allow_hyphen_values = true)]
    rho_kgm3: f64,
    /// Specific internal energy [J/kg] (also `--u`).
    #[arg(long = "u-jkg", alias = "u", allow_hyphen_values = true)]
    u_jkg: f64,
    /// Print a JSON object.
    #[arg(long)]
    json: bool,
}

/// `shatter eos`: pressure, sound speed and Tillotson domain of one state.
pub(crate) fn eos(args: EosArgs) -> anyhow::Result<()> {
    let EosArgs {
        material,
        rho_kgm3: rho,
        u_jkg: u,
        json,
    } = args;
    if !(rho > 0.0 && rho.is_finite()) {
        return Err(InputError(format!(
            "--rho-kgm3 must be a positive finite density in kg/m^3, got {}",
            Num(rho)
        ))
        .into());
    }
    if !(u.is_finite() && u >= 0.0) {
        // The equations of state take u >= 0: the solver evaluates a
        // negative u at 0, which here would print u = 0's state as this one.
        return Err(InputError(format!(
            "--u-jkg must be a finite specific energy of at least 0 J/kg, got {} (a run evaluates a negative u at 0 and counts it in summary.csv's n_u_negative)",
            Num(u)
        ))
        .into());
    }
    let m = Material::lookup(&material, None)?;
    let raw = m.eos.evaluate(rho, u);
    let hydro = m.eos.evaluate_strengthless(rho, u);
    // Finite inputs far outside any physical state (u = 1e308 J/kg) overflow
    // f64 in the equation of state: JSON would print null.
    if let Some((name, v)) = [
        ("pressure", raw.pressure_pa),
        ("sound speed", raw.sound_speed_mps),
        ("hydro pressure", hydro.pressure_pa),
    ]
    .into_iter()
    .find(|(_, v)| !v.is_finite())
    {
        return Err(InputError(format!(
            "the {name} of {} at rho = {rho:e} kg/m^3, u = {u:e} J/kg is {v}: this state lies beyond what f64 holds",
            m.name
        ))
        .into());
    }
    if json {
        let v = serde_json::json!({
            "material": m.name,
            "rho_kgm3": rho,
            "u_jkg": u,
            "pressure_pa": raw.pressure_pa,
            "sound_speed_mps": raw.sound_speed_mps,
            "domain": raw.domain.as_str(),
            "pressure_hydro_pa": hydro.pressure_pa,
        });
        say!("{}", serde_json::to_string_pretty(&v).context("JSON")?)?;
    } else {
        say!("material        {}", m.name)?;
        say!("domain          {}", raw.domain.as_str())?;
        say!("pressure_pa     {:e}", raw.pressure_pa)?;
        say!("sound_speed_mps {}", raw.sound_speed_mps)?;
        say!(
            "pressure_hydro_pa {:e}   (hydro model: no tension below the cut-off density)",
            hydro.pressure_pa
        )?;
    }
    Ok(())
}
