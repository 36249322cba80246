//! `gaitmap render`: a map slice as a picture over the arc length of two fingers.

use gaitmap::index::{MapId, MapKind};
use gaitmap::render::{pair_map, PairPicture};
use gaitmap::store::{Columns, MapFile, Output};
use gaitmap::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// Map file.
    file: PathBuf,
    /// M2 (the whole map), M3 with --fixed, or D3 with --removed.
    #[arg(long, required_unless_present = "surface")]
    map: Option<String>,
    /// Solids: draw the sampled surface instead, with the finger spheres of --grasp.
    #[arg(long, conflicts_with_all = ["map", "fixed", "removed"])]
    surface: bool,
    /// With --surface: a grasp to draw, as contact indices I,J,... (its membership in M_k is
    /// read from the file and given in the title).
    #[arg(long, value_delimiter = ',')]
    grasp: Vec<usize>,
    /// For D3: the contact index of the removed finger ρ.
    #[arg(long)]
    removed: Option<usize>,
    /// For M3: the contact index of the third finger.
    #[arg(long)]
    fixed: Option<usize>,
    /// Output PNG.
    #[arg(short, long)]
    output: PathBuf,
    /// Skip the map checksums.
    #[arg(long)]
    no_verify: bool,
}

pub(crate) fn run(a: Args) -> Result<()> {
    let output = super::output(&a.output, &[&a.file])?;
    let file = MapFile::open(&a.file, !a.no_verify)?;
    file.whole("render")?;
    if a.surface {
        return surface(&a, &file, &output);
    }
    if !a.grasp.is_empty() {
        return Err(Error::param("--grasp", "applies with --surface"));
    }
    let id: MapId = a.map.as_deref().expect("clap requires --map without --surface").parse()?;
    let view = file.map(id)?;
    let meta = file.meta();
    let n = meta.n;
    let check = |name: &str, v: Option<usize>| -> Result<usize> {
        let v = v.ok_or_else(|| Error::param(name, format!("{id} needs {name} IDX to pick a slice")))?;
        if v >= n {
            return Err(Error::param(name, format!("{v} (the file has contacts 0..{})", n - 1)));
        }
        Ok(v)
    };
    let unused = match (id.kind, id.k) {
        (MapKind::Equilibrium, 3) => a.removed.map(|_| "--removed"),
        (MapKind::Regrasp, 3) => a.fixed.map(|_| "--fixed"),
        _ => a.fixed.map(|_| "--fixed").or(a.removed.map(|_| "--removed")),
    };
    if let Some(flag) = unused {
        return Err(Error::param(flag, format!("does not apply to {id} (M3 takes --fixed, D3 --removed)")));
    }
    let reachable = meta.contacts.reachable();
    // Axes: arc length along a contour; a solid's contacts in sample order.
    let order: Vec<f64>;
    let (s, perimeter) = match &meta.contacts {
        Columns::Plane(c) => (&c.s, c.perimeter),
        Columns::Space(_) => {
            order = (0..n).map(|i| i as f64).collect();
            (&order, n as f64)
        }
    };
    let (mu, f_po) = (meta.params.mu(), meta.params.pull_off());
    let mut pic = PairPicture { title: String::new(), s, perimeter, reachable: &reachable, marked: None };
    let sorted = |mut v: Vec<u32>| {
        v.sort_unstable();
        v
    };
    let img = match (id.kind, id.k) {
        (MapKind::Equilibrium, 2) => {
            pic.title = format!("M2, N = {n}, mu = {mu}, f_po = {f_po}");
            pair_map(&pic, |i, j| view.contains(&sorted(vec![i as u32, j as u32])) == Some(true))
        }
        (MapKind::Equilibrium, 3) => {
            let f = check("--fixed", a.fixed)?;
            pic.title = format!("M3 with finger 3 at {f}, N = {n}, mu = {mu}");
            pic.marked = Some(f);
            pair_map(&pic, |i, j| {
                i != f && j != f && view.contains(&sorted(vec![i as u32, j as u32, f as u32])) == Some(true)
            })
        }
        (MapKind::Regrasp, 3) => {
            let rho = check("--removed", a.removed)?;
            pic.title = format!("D3 removing {rho}, N = {n}, mu = {mu}, f_po = {f_po}");
            pic.marked = Some(rho);
            pair_map(&pic, |i, j| view.contains_regrasp(&sorted(vec![i as u32, j as u32]), rho as u32) == Some(true))
        }
        _ => {
            return Err(Error::param(
                "--map",
                format!("{id} has no pair picture (use M2, M3 --fixed IDX or D3 --removed IDX)"),
            ))
        }
    };
    save(&a, &output, &img)
}

fn save(a: &Args, output: &Output, img: &image::RgbImage) -> Result<()> {
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| Error::param("--output", format!("PNG encoding failed: {e}")))?;
    super::write(output, &png)?;
    note!("wrote {} ({}×{})", a.output.display(), img.width(), img.height());
    Ok(())
}

/// `--surface`: a solid's contacts seen from a fixed direction, with a grasp's finger spheres.
fn surface(a: &Args, file: &MapFile, output: &Output) -> Result<()> {
    let meta = file.meta();
    let Columns::Space(c) = &meta.contacts else {
        return Err(Error::param("--surface", "applies to solids; a planar file has its slices (--map)"));
    };
    let n = meta.n;
    if let Some(&bad) = a.grasp.iter().find(|&&i| i >= n) {
        return Err(Error::param("--grasp", format!("{bad} (the file has contacts 0..{})", n - 1)));
    }
    let mut tuple: Vec<u32> = a.grasp.iter().map(|&i| i as u32).collect();
    tuple.sort_unstable();
    if tuple.windows(2).any(|w| w[0] == w[1]) {
        return Err(Error::param("--grasp", "contacts must be distinct"));
    }
    let status = match tuple.len() {
        0 => String::new(),
        k => match file.map(MapId::m(k)) {
            Ok(view) if view.contains(&tuple) == Some(true) => format!(", grasp in M{k}"),
            Ok(_) => format!(", grasp not in M{k}"),
            Err(_) => format!(", M{k} not in the file"),
        },
    };
    let points: Vec<[f64; 3]> = (0..n).map(|i| [c.x[i], c.y[i], c.z[i]]).collect();
    let normals: Vec<[f64; 3]> = (0..n).map(|i| [c.nx[i], c.ny[i], c.nz[i]]).collect();
    let title = format!(
        "N = {n}, r = {}, mu = {}, f_po = {}{status}",
        meta.params.radius(),
        meta.params.mu(),
        meta.params.pull_off()
    );
    let img =
        gaitmap::render::surface(&title, &points, &normals, &meta.contacts.reachable(), &a.grasp, meta.params.radius());
    save(a, output, &img)
}
