//! `wlmap simulate`: one cluster field, noiseless or one noise realisation, to a shear file.

use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use wlmap_io::{HeaderCard, Provenance, ShearFile};
use wlmap_sim::{FieldSimulator, FieldSpec, SimConfig};

/// Simulate the shear of an NFW cluster field (the paper's protocol by default).
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Virial mass in h⁻¹ M☉ (with --redshift; or use --field).
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// Cluster redshift, in (0, 2).
    #[arg(long, allow_negative_numbers = true)]
    redshift: Option<f64>,
    /// A paper field id (1 … 96); with --mass/--redshift, the id only seeds the noise.
    #[arg(long)]
    field: Option<u32>,
    /// Write the noiseless shear (no noise; NOISE holds the σ a realisation would have).
    #[arg(long, conflicts_with_all = ["realisation", "seed"])]
    noiseless: bool,
    /// Noise realisation index.
    #[arg(long)]
    realisation: Option<u64>,
    /// Master seed of the noise.
    #[arg(long, default_value_t = 20150101)]
    seed: u64,
    /// Write the 2D (galaxy-weighted projection of the 30 bins) data instead of the bins.
    #[arg(long)]
    projected: bool,
    /// Fixed concentration instead of the c(M, z) relation.
    #[arg(long, allow_negative_numbers = true)]
    concentration: Option<f64>,
    /// n × n sub-pixel sampling of the profile.
    #[arg(long, default_value_t = 1)]
    supersample: usize,
    /// Output shear file (FITS).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: SimulateArgs) -> Result<()> {
    let field = match (a.field, a.mass, a.redshift) {
        (Some(id), None, None) => FieldSpec::paper(id)?,
        (id, Some(m), Some(z)) => FieldSpec::new(id.unwrap_or(0), m, z, (32.0, 32.0))?,
        (_, Some(_), None) => bail!("--mass needs --redshift"),
        (_, None, Some(_)) => bail!("--redshift needs --mass"),
        (None, None, None) => bail!("give --field ID or --mass M --redshift Z"),
    };
    if !a.noiseless && a.realisation.is_none() {
        bail!("give --noiseless or --realisation R");
    }
    let mut config = SimConfig::paper();
    if let Some(c) = a.concentration {
        config.concentration = wlmap_sim::fixed_concentration(c)?;
    }
    config.supersample = a.supersample;
    let sim = FieldSimulator::new(&config, &field)?;
    let data = if a.noiseless {
        sim.noiseless().clone()
    } else {
        sim.realisation(a.seed, a.realisation.expect("checked above"))
    };
    let (data, survey) = if a.projected {
        (data.projected(), sim.survey().projected())
    } else {
        (data, sim.survey().clone())
    };
    let prov = Provenance {
        method: Some("simulate".into()),
        seed: (!a.noiseless).then_some(a.seed),
        field: Some(i64::from(field.id)),
        realisation: a.realisation.map(|r| r as i64),
        ..Provenance::default()
    };
    let mut header = prov.cards()?;
    let halo = sim.halo();
    header.push(HeaderCard::new(
        "MASS",
        field.mass_msun_h,
        "halo virial mass [h^-1 Msun]",
    )?);
    header.push(HeaderCard::new("ZHALO", field.z, "halo redshift")?);
    header.push(HeaderCard::new(
        "CONC",
        halo.c,
        "halo concentration r_vir/r_s",
    )?);
    header.push(HeaderCard::new(
        "RVIR",
        halo.r_vir,
        "physical virial radius [h^-1 Mpc]",
    )?);
    header.push(HeaderCard::new(
        "XHALO",
        field.position.0,
        "halo centre x [pixel, 0-based]",
    )?);
    header.push(HeaderCard::new(
        "YHALO",
        field.position.1,
        "halo centre y [pixel, 0-based]",
    )?);
    header.push(HeaderCard::new(
        "NOISELES",
        a.noiseless,
        "true: no noise added",
    )?);
    header.push(HeaderCard::new(
        "PROJECTD",
        a.projected,
        "true: 2D projection of the bins",
    )?);
    header.push(HeaderCard::new(
        "SUPERSAM",
        a.supersample as i64,
        "sub-pixel sampling n (n x n)",
    )?);
    header.push(HeaderCard::new(
        "MSTAR",
        wlmap_halo::ConcentrationModel::default().m_star,
        "M* of c(M,z) [h^-1 Msun]",
    )?);
    header.push(HeaderCard::new(
        "PHOTOZ",
        "forward",
        "photo-z model (docs/methods/simulation.md 8.1)",
    )?);
    let file = ShearFile {
        survey,
        data,
        counts: None,
        header,
    };
    wlmap_io::write_shear_fits(&a.out, &file)
        .with_context(|| format!("writing {}", a.out.display()))?;
    eprintln!(
        "wrote {} (field {}, M = {:.3e} h^-1 Msun, z = {}, c = {:.4}, {} bin(s), {})",
        a.out.display(),
        field.id,
        field.mass_msun_h,
        field.z,
        halo.c,
        file.data.n_bins(),
        if a.noiseless {
            "noiseless".to_string()
        } else {
            format!(
                "realisation {} of seed {}",
                a.realisation.unwrap_or(0),
                a.seed
            )
        }
    );
    Ok(())
}
