//! `gaitmap render`: a map slice, or two maps overlaid, as a picture over the positions of two
//! fingers; or a solid's sampled surface. SVG or PNG by the output's extension.

use gaitmap::index::{MapId, MapKind};
use gaitmap::model::domain::show;
use gaitmap::render::{pair_map, Figure, Format, Layer, PairPicture, SurfacePicture};
use gaitmap::store::{Columns, MapFile, MapView, Meta};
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
    /// Overlay this map file's map in a second colour (same contacts), like the paper's Fig. 6
    /// (e.g. the same part without and with adhesion).
    #[arg(long, conflicts_with = "surface")]
    compare: Option<PathBuf>,
    /// Output picture, .svg or .png by its extension; repeat for both.
    #[arg(short, long, required = true)]
    output: Vec<PathBuf>,
    /// Skip the map checksums.
    #[arg(long)]
    no_verify: bool,
}

pub(crate) fn run(a: Args) -> Result<()> {
    let mut inputs = vec![a.file.as_path()];
    inputs.extend(a.compare.as_deref());
    let outputs = super::picture_outputs(&a.output, &inputs, &[], "--output")?;
    let file = MapFile::open(&a.file, !a.no_verify)?;
    file.whole("render")?;
    let figure = if a.surface {
        surface(&a, &file)?
    } else {
        if !a.grasp.is_empty() {
            return Err(Error::param("--grasp", "applies with --surface"));
        }
        let other = match a.compare.as_deref() {
            Some(path) => Some(overlaid(&a, &file, path)?),
            None => None,
        };
        slice(&a, &file, other.as_ref())?
    };
    super::write_figure(&figure, &outputs)?;
    let (w, h) = figure.size();
    let px = |v: u32| (v as f32 * figure.png_scale()).round() as u32;
    for ((format, _), path) in outputs.iter().zip(&a.output) {
        match format {
            Format::Svg => note!("wrote {} ({w}×{h} SVG)", path.display()),
            Format::Png => note!("wrote {} ({}×{})", path.display(), px(w), px(h)),
        }
    }
    Ok(())
}

/// The `--compare` file, checked: a second file, whole, of the same contacts as FILE (saying
/// what differs otherwise: the sampling, the finger's reach, or the contacts).
fn overlaid(a: &Args, file: &MapFile, path: &std::path::Path) -> Result<MapFile> {
    if same_file::is_same_file(path, &a.file).unwrap_or(false) {
        return Err(Error::param("--compare", format!("{} is FILE itself; give a second map file", path.display())));
    }
    let other = MapFile::open(path, !a.no_verify)?;
    other.whole("render --compare")?;
    let (mine, theirs) = (file.meta(), other.meta());
    if theirs.contacts == mine.contacts {
        return Ok(other);
    }
    let why = if theirs.n != mine.n {
        format!("it has N = {}, FILE N = {}", theirs.n, mine.n)
    } else if theirs.contacts.reachable() != mine.contacts.reachable() {
        let (r1, r2) = (show(theirs.params.radius()), show(mine.params.radius()));
        format!("its reachable contacts differ (finger radius {r1} against {r2})")
    } else {
        "its contact positions or normals differ".to_string()
    };
    Err(Error::param(
        "--compare",
        format!("{}: {why}; an overlay needs the contacts of {}", path.display(), a.file.display()),
    ))
}

/// Which slice of a map to draw, checked against the file.
#[derive(Clone, Copy)]
enum Slice {
    M2,
    M3(usize),
    D3(usize),
}

/// The pair picture of one map, or of two overlaid.
fn slice(a: &Args, file: &MapFile, other: Option<&MapFile>) -> Result<Figure> {
    let id: MapId = a.map.as_deref().expect("clap requires --map without --surface").parse()?;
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
    let slice = match (id.kind, id.k) {
        (MapKind::Equilibrium, 2) => Slice::M2,
        (MapKind::Equilibrium, 3) => Slice::M3(check("--fixed", a.fixed)?),
        (MapKind::Regrasp, 3) => Slice::D3(check("--removed", a.removed)?),
        _ => {
            return Err(Error::param(
                "--map",
                format!("{id} has no pair picture (use M2, M3 --fixed IDX or D3 --removed IDX)"),
            ))
        }
    };
    let views = std::iter::once(file).chain(other).map(|f| f.map(id)).collect::<Result<Vec<_>>>()?;
    let reachable = meta.contacts.reachable();
    // Axes: arc length along a contour; a solid's contacts in sample order.
    let order: Vec<f64>;
    let (s, length, axis) = match &meta.contacts {
        Columns::Plane(c) => (&c.s, c.perimeter, "arc length s"),
        Columns::Space(_) => {
            order = (0..n).map(|i| i as f64).collect();
            (&order, n as f64, "contact index")
        }
    };
    let metas: Vec<&Meta> = std::iter::once(file).chain(other).map(|f| f.meta()).collect();
    // µ and f_po, each in the title where the maps share it, else in the legend; maps of the
    // same physics are told apart by file name (by path where the names agree too).
    let params = |m: &Meta| [format!("µ = {}", show(m.params.mu())), format!("f_po = {}", show(m.params.pull_off()))];
    let differs = [0, 1].map(|i| metas.iter().any(|m| params(m)[i] != params(meta)[i]));
    let pick = |m: &Meta, differing: bool| {
        let kept = params(m).into_iter().zip(differs).filter(|&(_, d)| d == differing);
        kept.map(|(p, _)| p).collect::<Vec<_>>().join(", ")
    };
    let paths: Vec<&std::path::Path> = std::iter::once(a.file.as_path()).chain(a.compare.as_deref()).collect();
    let labels: Vec<String> = if metas.len() == 1 {
        vec![format!("in {id}")]
    } else if differs.contains(&true) {
        metas.iter().map(|m| pick(m, true)).collect()
    } else {
        let names: Vec<String> = paths
            .iter()
            .map(|p| p.file_name().map_or_else(|| p.display().to_string(), |f| f.to_string_lossy().into()))
            .collect();
        if names[0] == names[1] {
            paths.iter().map(|p| p.display().to_string()).collect()
        } else {
            names
        }
    };
    let members: Vec<Box<dyn Fn(usize, usize) -> bool + '_>> = views.iter().map(|v| member(v, slice)).collect();
    let layers: Vec<Layer<'_>> =
        members.iter().zip(&labels).map(|(m, label)| Layer { label: label.clone(), member: m.as_ref() }).collect();
    let shared = pick(meta, false);
    let of = if shared.is_empty() { shared } else { format!(", {shared}") };
    let (what, marked) = match slice {
        Slice::M2 => ("M2".to_string(), None),
        Slice::M3(f) => (format!("M3 with finger 3 at {f}"), Some((f, format!("finger 3 at contact {f}")))),
        Slice::D3(r) => {
            (format!("D3, finger lifted from contact {r}"), Some((r, format!("lifted finger at contact {r}"))))
        }
    };
    let pic = PairPicture {
        title: format!("{what}: N = {n}, r = {}{of}", show(meta.params.radius())),
        s,
        length,
        axis,
        reachable: &reachable,
        marked,
    };
    pair_map(&pic, &layers)
}

/// Whether contacts i < j complete the slice's tuple in `view`.
fn member<'v>(view: &'v MapView<'v>, slice: Slice) -> Box<dyn Fn(usize, usize) -> bool + 'v> {
    match slice {
        Slice::M2 => Box::new(move |i, j| view.contains(&[i as u32, j as u32]) == Some(true)),
        Slice::M3(f) => Box::new(move |i, j| {
            let mut t = [i as u32, j as u32, f as u32];
            t.sort_unstable();
            i != f && j != f && view.contains(&t) == Some(true)
        }),
        Slice::D3(r) => Box::new(move |i, j| view.contains_regrasp(&[i as u32, j as u32], r as u32) == Some(true)),
    }
}

/// `--surface`: a solid's contacts seen from a fixed direction, with a grasp's finger spheres.
fn surface(a: &Args, file: &MapFile) -> Result<Figure> {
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
        "N = {n}, r = {}, µ = {}, f_po = {}{status}",
        show(meta.params.radius()),
        show(meta.params.mu()),
        show(meta.params.pull_off())
    );
    let reachable = meta.contacts.reachable();
    gaitmap::render::surface(&SurfacePicture {
        title,
        points: &points,
        normals: &normals,
        reachable: &reachable,
        grasp: &a.grasp,
        radius: meta.params.radius(),
    })
}
