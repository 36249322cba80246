"""gaitmap: grasp maps for planning finger gaits with friction and adhesion.

The equilibrium maps M_k (which k-finger grasps hold the object) and the re-grasping maps D_k
(from which grasps a finger can be lifted off) of a planar part or a solid, as computed by the
`gaitmap` command line, from Python:

>>> import gaitmap
>>> mf = gaitmap.generate("data/part.csv", samples=180, fingers=3, mu=0.3, adhesion=1.5, radius=7)
>>> mf["M3"].contains((10, 70, 130))      # any order of indices
>>> words = mf["M2"].words()              # a read-only numpy view of the mapped file, no copy
>>> plan = gaitmap.plan(mf, 220)          # the JSON of `gaitmap plan --json`, as a dict
>>> gaitmap.validate_plan(plan, mf)       # [] for a valid plan

Errors are Python exceptions with the command line's messages: ValueError for bad
parameters and inputs (a corrupted map file included), OSError (FileNotFoundError,
PermissionError) for files, KeyboardInterrupt when Ctrl-C stops a computation, RuntimeError
when the planner finds no plan.
"""

from . import _native
from ._native import Contacts, Map, MapFile

__version__ = _native.__version__
__all__ = ["Contacts", "Map", "MapFile", "open", "sample", "generate", "plan", "validate_plan"]


def open(path, verify=True):
    """Open a .gmap map file.

    The file is memory-mapped, not read: opening a map of gigabytes costs no memory. Its header
    is always checked; with ``verify`` (the default) every map's CRC-32 is checked too, as the
    command line does (``verify=False`` is its ``--no-verify``).

    Parameters
    ----------
    path : str or os.PathLike
        The map file.
    verify : bool
        Check every map's checksum.

    Returns
    -------
    MapFile
        ``.n``, ``.fingers``, ``.params`` (dict), ``.contacts`` (dict of numpy arrays, the
        CSV's columns), ``.counts`` (dict), ``.maps`` (names), ``mf["M3"]`` (a Map).

    Raises
    ------
    FileNotFoundError, PermissionError, OSError
        The file cannot be opened.
    ValueError
        Not a map file, truncated, corrupted or of a newer format.

    Notes
    -----
    As with any memory-mapped file, another program truncating the file while it is open
    makes reading its words fail with SIGBUS. gaitmap itself never does: it writes a new file
    and renames it over the old one, so open maps keep their old words.
    """
    return _native.open(path, verify)


def sample(shape, samples, radius):
    """Sample contacts on a shape.

    Parameters
    ----------
    shape : str
        Planar: ``circle:R``, ``ellipse:A,B``, ``superellipse:A,B,P``,
        ``fourier:R,a1,b1,...`` or a closed polygon as a ``.csv`` of x,y rows or an ``.svg``
        path. Solid: ``sphere:R``, ``ellipsoid:A,B,C``, ``superquadric:A,B,C,E1,E2`` or a
        closed ``.obj``/``.stl`` mesh. Lengths in your unit (the examples use µm).
    samples : int
        Number of contacts N, spread evenly by arc length (planar) or area (solids).
    radius : float
        Finger radius r, in the shape's unit: a contact is reachable when a finger disc (or
        sphere) of this radius touching it does not cut the shape.

    Returns
    -------
    Contacts
        ``len()``, ``.columns`` (dict of numpy arrays), ``.solid``, ``.to_csv(path)``; pass it
        to :func:`generate`.
    """
    return _native.sample(shape, samples, radius)


def generate(contacts_or_shape, fingers, mu, radius, adhesion=0.0, adhesion_model="exact", wext=None,
             backend="auto", path=None, progress=None, samples=None, cone_edges=None, torsion=None, origin=None):
    """Compute the maps M_1..M_K and D_2..D_K of a contact set.

    The computation runs without the GIL, on every core (or the GPU); Ctrl-C stops it at the
    next tile with KeyboardInterrupt, leaving no file behind.

    Parameters
    ----------
    contacts_or_shape : Contacts, str or os.PathLike
        :class:`Contacts` from :func:`sample`; a contact-set CSV (``s,x,y,nx,ny[,reachable]``
        planar, ``x,y,z,nx,ny,nz[,reachable]`` solid); or, with ``samples``, a shape spec as
        :func:`sample` takes.
    fingers : int
        Number of fingers K (1..4): maps M_1..M_K and D_2..D_K.
    mu : float
        Coulomb friction coefficient µ ≥ 0 (dimensionless).
    radius : float
        Finger radius r, in the contacts' unit of length (µm in the examples).
    adhesion : float
        Pull-off force f_po ≥ 0, in your unit of force (µN in the examples); 0: no adhesion.
    adhesion_model : {"exact", "eq7"}
        Whether the remaining fingers' own adhesion counts when one is removed (``eq7`` is the
        paper's Eq. 7 literally).
    wext : sequence of float, optional
        External wrench at the torque reference point: (FX, FY, TZ) planar, (FX, FY, FZ, TX,
        TY, TZ) solid; forces in the unit of ``adhesion``, torques in force × length. Zero by
        default.
    backend : {"auto", "gpu", "cpu", "reference"}
        Who computes; every backend writes the same bits.
    path : str or os.PathLike, optional
        Where to write the map file (replaced atomically). None: a temporary file, removed
        once mapped.
    progress : callable, optional
        Called as ``progress(done, total)`` (tuples) after each tile.
    samples : int, optional
        Sample this many contacts of the shape spec ``contacts_or_shape``.
    cone_edges : int, optional
        Solids: edges m of each friction pyramid (default 8).
    torsion : float, optional
        Solids: soft fingers with torsional friction γ, a length (default 0, point contacts).
    origin : (float, float, float), optional
        Solids: the torque reference point, in the contacts' unit of length (default: the
        volume centroid of a sampled solid, the mean contact of a CSV).

    Returns
    -------
    MapFile
        The maps, memory-mapped.

    Raises
    ------
    ValueError
        A parameter outside its range, contacts outside the input domain, a bad CSV.
    OSError
        A file cannot be read or written.
    KeyboardInterrupt
        Ctrl-C.
    """
    return _native.generate(contacts_or_shape, fingers, mu, radius, adhesion, adhesion_model, wext, backend,
                            path, progress, samples, cone_edges, torsion, origin)


def plan(map_file, rotate_deg, start=None, weight=1.0, on_demand=False, fingers=None, objective="distance",
         seeds=64, max_expansions=3_000_000, max_memory=4 << 30):
    """Plan a rotation of a planar part by rolling and finger gaiting (A* over the maps).

    Parameters
    ----------
    map_file : MapFile
        The maps to plan over (planar, a whole file, not a shard's part).
    rotate_deg : float
        Rotation to achieve, degrees; negative turns clockwise; beyond the goal tolerance of
        1e-9 rad, at most ±36000.
    start : sequence of int, optional
        The initial grasp (contact indices of fingers 1, 2[, 3]); None lets the planner pick.
    weight : float
        Heuristic weight ≥ 1: 1 gives optimal plans; e.g. 1.5 searches less and returns plans
        at most 1.5 times costlier.
    on_demand : bool
        Decide each tuple the search touches with the CPU kernel (from the file's contacts and
        physics) instead of reading the file's words.
    fingers : int, optional
        Number of fingers F (default: the file's K).
    objective : {"distance", "regrasps"}
        Minimise the distance the fingers travel, or the number of re-grasps first.
    seeds : int
        Candidate starts of the multi-source search (0: every grasp).
    max_expansions, max_memory : int
        Budgets: search expansions, and bytes of the search's tables.

    Returns
    -------
    dict
        The plan, in the JSON shape of ``gaitmap plan --json``.

    Raises
    ------
    RuntimeError
        No plan exists, or the budgets ran out (the message says which).
    ValueError
        Bad parameters, or a file the planner cannot use (a solid, a part).
    KeyboardInterrupt
        Ctrl-C.
    """
    return _native.plan(map_file, rotate_deg, start, weight, on_demand, fingers, objective, seeds,
                        max_expansions, max_memory)


def validate_plan(plan, map_file):
    """Replay a plan against a map file and the kinematics, independently of the planner.

    Parameters
    ----------
    plan : dict or str
        A plan as :func:`plan` returns it, or its JSON text (``gaitmap plan -o``).
    map_file : MapFile
        The maps to check it against.

    Returns
    -------
    list of str
        The problems found; empty for a valid plan.
    """
    return _native.validate_plan(plan, map_file)
