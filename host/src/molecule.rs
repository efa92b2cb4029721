//! Molecules as spheres: one per atom at its van der Waals radius, in its
//! CPK colour, and a camera that frames them.
//!
//! PDB (`.pdb`, `.ent`) and mmCIF (`.cif`, `.mmcif`) files are read with
//! [`pdbtbx`], the first model only; XYZ files (an atom count, a comment
//! line, then one `element x y z` line per atom) with the small reader
//! here. Coordinates stay in the file's units (Ångström), in the file's
//! axes: the host's axes (x right, y down, z forward) are right-handed as
//! the files' are, so a structure is seen turned, never mirrored.
//!
//! A file that cannot be read, is not a structure, is truncated, holds an
//! atom of no known element or holds no atoms is one [`Error::Molecule`]
//! line.

use std::cell::Cell;
use std::io::BufReader;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::sync::Once;

use spherecast_core::{Camera, Material, Rgb, Sphere, Vec3};

use crate::Error;

/// Whether `path` names a molecule file by its extension: `.pdb`, `.ent`,
/// `.cif`, `.mmcif` or `.xyz`, in any case.
pub fn is_molecule(path: &Path) -> bool {
    kind(path).is_some()
}

/// The file formats, by extension.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Pdb,
    Mmcif,
    Xyz,
}

fn kind(path: &Path) -> Option<Kind> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "pdb" | "ent" => Some(Kind::Pdb),
        "cif" | "mmcif" => Some(Kind::Mmcif),
        "xyz" => Some(Kind::Xyz),
        _ => None,
    }
}

/// An atom as a file gives it: its element and position.
struct Atom {
    element: pdbtbx::Element,
    position: Vec3,
}

/// The surface of every atom: albedo 1, a modest gloss (a quarter of the
/// light specular, a broad highlight), tinted by the element's colour.
const SURFACE: Material = Material::glossy(1.0, 0.25, 20.0);

/// The atoms of the molecule file at `path`, one sphere each, in file
/// order: centred on the atom, of its element's van der Waals radius
/// (Bondi's), albedo 1 with a modest gloss (specular 0.25, shininess 20)
/// in the element's CPK colour (Jmol's).
///
/// The format follows the extension (see [`is_molecule`]); PDB and mmCIF
/// files give their first model only, XYZ files their first frame.
///
/// # Errors
/// [`Error::Molecule`], one line: a file that cannot be opened, an
/// extension that names no molecule format, a file the format's reader
/// rejects or that is truncated, an atom whose element is not known or
/// whose position is not finite (in `f32`), and a file of no atoms.
pub fn load_atoms(path: &Path) -> Result<Vec<Sphere>, Error> {
    let fail = |message: String| Error::Molecule {
        path: path.to_owned(),
        message,
    };
    let Some(kind) = kind(path) else {
        return Err(fail(
            "not a molecule file: the extension must be .pdb, .ent, .cif, .mmcif or .xyz".into(),
        ));
    };
    let atoms = match kind {
        Kind::Xyz => {
            let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
            read_xyz(&text_of(&bytes)).map_err(fail)?
        }
        Kind::Pdb | Kind::Mmcif => read_pdbtbx(path, kind).map_err(fail)?,
    };
    if atoms.is_empty() {
        return Err(fail("the file holds no atoms".into()));
    }
    Ok(atoms.iter().map(sphere).collect())
}

/// A molecule file's text: UTF-8 (any invalid byte replaced) without the
/// byte-order mark that editors on Windows write first, which would
/// otherwise be read as part of the atom count or the first record (the
/// TOML and CSV readers already skip it).
fn text_of(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes))
}

/// An atom's sphere.
fn sphere(atom: &Atom) -> Sphere {
    let symbol = atom.element.symbol();
    let material = SURFACE.with_color(cpk_color(symbol));
    Sphere::new(atom.position, vdw_radius(symbol), material)
}

/// A PDB or mmCIF file's atoms, through pdbtbx (its loose checks: a
/// file's oddities are not our business unless they break the reading).
fn read_pdbtbx(path: &Path, kind: Kind) -> Result<Vec<Atom>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot open: {e}"))?;
    let text = text_of(&bytes);
    let text = match kind {
        Kind::Pdb => std::borrow::Cow::Owned(complete_pdb(&text)?),
        _ => text,
    };
    let mut options = pdbtbx::ReadOptions::new();
    options
        .set_format(match kind {
            Kind::Mmcif => pdbtbx::Format::Mmcif,
            _ => pdbtbx::Format::Pdb,
        })
        .set_level(pdbtbx::StrictnessLevel::Loose)
        .set_only_first_model(true);
    let (pdb, _warnings) = without_panics(|| options.read_raw(BufReader::new(text.as_bytes())))?
        .map_err(|errors| describe(&errors))?;
    let mut atoms = Vec::with_capacity(pdb.atom_count());
    for atom in pdb.atoms() {
        let named = || format!("atom {} (`{}`)", atom.serial_number(), atom.name());
        let Some(&element) = atom.element() else {
            return Err(format!(
                "{}: no known element (from its element field or its name)",
                named()
            ));
        };
        let (x, y, z) = atom.pos();
        let position = Vec3::new(x as f32, y as f32, z as f32);
        if !position.is_finite() {
            return Err(format!("{}: the position is too large for f32", named()));
        }
        atoms.push(Atom { element, position });
    }
    Ok(atoms)
}

/// Runs `read`, pdbtbx's reader, which panics on some lines its loose
/// mode lets through (0.12 `expect`s a residue name it can use: a blank
/// one, or a short `ATOM` line, panics): such a panic is a file it cannot
/// read, reported as its errors are, on one line, and its message is
/// kept off the terminal.
fn without_panics<T>(read: impl FnOnce() -> T) -> Result<T, String> {
    thread_local! {
        static QUIET: Cell<bool> = const { Cell::new(false) };
    }
    static HOOK: Once = Once::new();
    // One hook for the process, silent only on a thread inside `read`:
    // every other panic still reaches the hook that was there before.
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    QUIET.with(|quiet| quiet.set(true));
    let result = panic::catch_unwind(AssertUnwindSafe(read));
    QUIET.with(|quiet| quiet.set(false));
    result.map_err(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no reason given".to_owned());
        // On one line, whatever the message.
        let why = why.split_whitespace().collect::<Vec<_>>().join(" ");
        format!("not a structure pdbtbx can read (it gave up: {why})")
    })
}

/// PDB text with every `ATOM` and `HETATM` line that has its coordinates
/// (54 columns) made whole for pdbtbx, which rejects a line shorter than
/// 78 columns and guesses a missing element from the whole atom name
/// (`CA`, the alpha carbon, as calcium). Older files and many programs
/// stop after the coordinates (54), occupancy (60) or B factor (66), and
/// leave the element columns (77-78) blank. Such a line gets occupancy 1
/// and B factor 0 where they are missing, and the element the PDB format
/// puts in the name's first two columns ([`element_of_name`]). A line cut
/// before its coordinates end is an error: pdbtbx rejects most of them,
/// but let a bare `ATOM` at the end of a cut file through, unread.
fn complete_pdb(text: &str) -> Result<String, String> {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    for (n, line) in text.lines().enumerate() {
        let record = line.get(..6).unwrap_or(line).trim_end();
        let hetero = record == "HETATM";
        let atom = hetero || record == "ATOM";
        if atom && line.len() < 54 {
            return Err(format!(
                "line {}: Line too short: the {record} record ends at column {}, \
                 before its coordinates end (column 54)",
                n + 1,
                line.chars().count(),
            ));
        }
        if !atom || !line.is_ascii() {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let mut fixed = format!("{line:<78}");
        for (range, default) in [(54..60, "  1.00"), (60..66, "  0.00")] {
            if fixed[range.clone()].trim().is_empty() {
                fixed.replace_range(range, default);
            }
        }
        let given = fixed[76..78].trim();
        if is_heavy_hydrogen(given) {
            fixed.replace_range(76..78, " H");
        } else if given.is_empty()
            && let Some(symbol) = element_of_name(&fixed[12..16], hetero)
        {
            fixed.replace_range(76..78, &format!("{symbol:>2}"));
        }
        out.push_str(&fixed);
        out.push('\n');
    }
    Ok(out)
}

/// Deuterium or tritium (`D`, `T`, any case), which pdbtbx does not know
/// as elements and neutron structures use: drawn as hydrogen.
fn is_heavy_hydrogen(symbol: &str) -> bool {
    symbol.eq_ignore_ascii_case("D") || symbol.eq_ignore_ascii_case("T")
}

/// The element a PDB atom name (columns 13-16) stands for, by the
/// format's rule: the element symbol is right-justified in the first two
/// columns (` CA ` is a carbon, `CA  ` a calcium, `1HB2` a hydrogen).
/// `ATOM` records hold the standard residues, whose atoms are all named
/// by a one-letter element; a four-letter `HETATM` name starting with H is
/// a hydrogen, as in PDB version 3.
fn element_of_name(name: &str, hetero: bool) -> Option<&'static str> {
    let letters: String = name
        .trim()
        .trim_start_matches(|c: char| c.is_ascii_digit())
        .chars()
        .take_while(char::is_ascii_alphabetic)
        .collect();
    let one = || pdbtbx::Element::from_symbol(letters.get(..1)?).map(|e| e.symbol());
    let column_13 = name.as_bytes().first().copied().unwrap_or(b' ');
    let hydrogen_name = name.trim().len() == 4 && letters.starts_with('H');
    if !hetero || !column_13.is_ascii_alphabetic() || hydrogen_name {
        return one();
    }
    letters
        .get(..2)
        .and_then(pdbtbx::Element::from_symbol)
        .map(|e| e.symbol())
        .or_else(one)
}

/// pdbtbx's first breaking error, else its first error that fails the
/// loose checks, else its first error, as one line: its title, where, and
/// its explanation. (Not simply the first: a file cut inside an `ATOM`
/// line was blamed on a short `HEADER`, a warning the loose checks let
/// through.)
fn describe(errors: &[pdbtbx::PDBError]) -> String {
    let first = errors
        .iter()
        .find(|e| e.level() == pdbtbx::ErrorLevel::BreakingError)
        .or_else(|| {
            errors
                .iter()
                .find(|e| e.fails(pdbtbx::StrictnessLevel::Loose))
        })
        .or(errors.first());
    let Some(e) = first else {
        return "not a readable structure".into();
    };
    // pdbtbx's check after reading: say it as the XYZ reader does.
    if e.short_description() == "No Atoms" {
        return "the file holds no atoms".into();
    }
    let line = match e.context() {
        // pdbtbx counts lines from 1.
        pdbtbx::Context::Line { linenumber, .. }
        | pdbtbx::Context::FullLine { linenumber, .. }
        | pdbtbx::Context::Range {
            start_linenumber: linenumber,
            ..
        }
        | pdbtbx::Context::RangeHighlights {
            start_linenumber: linenumber,
            ..
        } => format!("line {linenumber}: "),
        _ => String::new(),
    };
    crate::error::one_line(&format!(
        "{line}{}: {}",
        e.short_description(),
        e.long_description()
    ))
}

/// The XYZ format's first frame: an atom count, a comment line, then
/// `count` lines of an element (symbol in any case, `D` or `T` for
/// hydrogen's isotopes, or atomic number) and three coordinates; further
/// columns and lines are ignored.
fn read_xyz(text: &str) -> Result<Vec<Atom>, String> {
    let mut lines = text.lines();
    let first = lines.next().map(str::trim).unwrap_or_default();
    if first.is_empty() {
        return Err("line 1: no atom count (an XYZ file starts with its number of atoms)".into());
    }
    let count: usize = first.parse().map_err(|_| {
        format!(
            "line 1: `{}` is not an atom count (a whole number starting an XYZ file)",
            first.escape_debug()
        )
    })?;
    if count == 0 {
        return Err("the file holds no atoms (the count on line 1 is 0)".into());
    }
    if lines.next().is_none() {
        return Err("truncated: the comment line (line 2) is missing".into());
    }
    // The count is the file's word; the lines read prove it.
    let mut atoms = Vec::with_capacity(count.min(1 << 16));
    for k in 0..count {
        let line_no = k + 3;
        let line = lines.next().ok_or_else(|| {
            format!("truncated: {count} atoms announced on line 1, {k} found (line {line_no} is missing)")
        })?;
        let mut fields = line.split_whitespace();
        let symbol = fields
            .next()
            .ok_or_else(|| format!("line {line_no}: no atom on the line"))?;
        let element = symbol
            .parse::<usize>()
            .ok()
            .and_then(pdbtbx::Element::new)
            .or_else(|| pdbtbx::Element::from_symbol(symbol))
            .or_else(|| is_heavy_hydrogen(symbol).then_some(pdbtbx::Element::H))
            .ok_or_else(|| {
                format!(
                    "line {line_no}: unknown element `{}`",
                    symbol.escape_debug()
                )
            })?;
        let mut coordinate = |axis: &str| -> Result<f32, String> {
            let text = fields
                .next()
                .ok_or_else(|| format!("line {line_no}: the {axis} coordinate is missing"))?;
            let shown = || text.escape_debug().to_string();
            let v: f64 = text.parse().map_err(|_| {
                format!(
                    "line {line_no}: the {axis} coordinate `{}` is not a number",
                    shown()
                )
            })?;
            let v = v as f32;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!(
                    "line {line_no}: the {axis} coordinate `{}` is not a finite number",
                    shown()
                ))
            }
        };
        let position = Vec3::new(coordinate("x")?, coordinate("y")?, coordinate("z")?);
        atoms.push(Atom { element, position });
    }
    Ok(atoms)
}

/// The radius of an element that [`BONDI`] does not list (the transition
/// metals but nickel, copper, zinc, palladium, silver, cadmium, platinum,
/// gold and mercury; the lanthanides; most actinides). 2 Å is about the
/// middle of the listed metals' radii.
const FALLBACK_RADIUS: f32 = 2.0;

/// Van der Waals radii in Ångström, by element symbol.
///
/// A. Bondi, "van der Waals Volumes and Radii", J. Phys. Chem. 68 (1964)
/// 441, table I (hydrogen his 1.20 Å, not Rowland and Taylor's later
/// 1.10 Å); the main-group elements Bondi has no value for (Be, B, Al,
/// Ca, Ge, Rb, Sr, Sb, Cs, Ba, Bi, Po, At, Rn, Fr, Ra) from M. Mantina et
/// al., "Consistent van der Waals Radii for the Whole Main Group", J.
/// Phys. Chem. A 113 (2009) 5806, table 12, which keeps Bondi's values.
const BONDI: &[(&str, f32)] = &[
    ("H", 1.20),
    ("He", 1.40),
    ("Li", 1.82),
    ("Be", 1.53),
    ("B", 1.92),
    ("C", 1.70),
    ("N", 1.55),
    ("O", 1.52),
    ("F", 1.47),
    ("Ne", 1.54),
    ("Na", 2.27),
    ("Mg", 1.73),
    ("Al", 1.84),
    ("Si", 2.10),
    ("P", 1.80),
    ("S", 1.80),
    ("Cl", 1.75),
    ("Ar", 1.88),
    ("K", 2.75),
    ("Ca", 2.31),
    ("Ni", 1.63),
    ("Cu", 1.40),
    ("Zn", 1.39),
    ("Ga", 1.87),
    ("Ge", 2.11),
    ("As", 1.85),
    ("Se", 1.90),
    ("Br", 1.85),
    ("Kr", 2.02),
    ("Rb", 3.03),
    ("Sr", 2.49),
    ("Pd", 1.63),
    ("Ag", 1.72),
    ("Cd", 1.58),
    ("In", 1.93),
    ("Sn", 2.17),
    ("Sb", 2.06),
    ("Te", 2.06),
    ("I", 1.98),
    ("Xe", 2.16),
    ("Cs", 3.43),
    ("Ba", 2.68),
    ("Pt", 1.72),
    ("Au", 1.66),
    ("Hg", 1.55),
    ("Tl", 1.96),
    ("Pb", 2.02),
    ("Bi", 2.07),
    ("Po", 1.97),
    ("At", 2.02),
    ("Rn", 2.20),
    ("Fr", 3.48),
    ("Ra", 2.83),
    ("U", 1.86),
];

/// The van der Waals radius of the element `symbol` (as pdbtbx writes it:
/// upper case), [`FALLBACK_RADIUS`] for one [`BONDI`] does not list.
fn vdw_radius(symbol: &str) -> f32 {
    BONDI
        .iter()
        .find(|(s, _)| s.eq_ignore_ascii_case(symbol))
        .map_or(FALLBACK_RADIUS, |&(_, r)| r)
}

/// The colour of an element that [`CPK`] does not list: Jmol's deep pink
/// for an unknown atom.
const FALLBACK_COLOR: u32 = 0xff1493;

/// CPK colours as `0xRRGGBB`, by element symbol: Jmol's element colour
/// table ("Jmol Colors", the palette most viewers now call CPK), for the
/// elements up to barium and the heavy ones molecules commonly hold.
const CPK: &[(&str, u32)] = &[
    ("H", 0xffffff),
    ("He", 0xd9ffff),
    ("Li", 0xcc80ff),
    ("Be", 0xc2ff00),
    ("B", 0xffb5b5),
    ("C", 0x909090),
    ("N", 0x3050f8),
    ("O", 0xff0d0d),
    ("F", 0x90e050),
    ("Ne", 0xb3e3f5),
    ("Na", 0xab5cf2),
    ("Mg", 0x8aff00),
    ("Al", 0xbfa6a6),
    ("Si", 0xf0c8a0),
    ("P", 0xff8000),
    ("S", 0xffff30),
    ("Cl", 0x1ff01f),
    ("Ar", 0x80d1e3),
    ("K", 0x8f40d4),
    ("Ca", 0x3dff00),
    ("Sc", 0xe6e6e6),
    ("Ti", 0xbfc2c7),
    ("V", 0xa6a6ab),
    ("Cr", 0x8a99c7),
    ("Mn", 0x9c7ac7),
    ("Fe", 0xe06633),
    ("Co", 0xf090a0),
    ("Ni", 0x50d050),
    ("Cu", 0xc88033),
    ("Zn", 0x7d80b0),
    ("Ga", 0xc28f8f),
    ("Ge", 0x668f8f),
    ("As", 0xbd80e3),
    ("Se", 0xffa100),
    ("Br", 0xa62929),
    ("Kr", 0x5cb8d1),
    ("Rb", 0x702eb0),
    ("Sr", 0x00ff00),
    ("Y", 0x94ffff),
    ("Zr", 0x94e0e0),
    ("Nb", 0x73c2c9),
    ("Mo", 0x54b5b5),
    ("Tc", 0x3b9e9e),
    ("Ru", 0x248f8f),
    ("Rh", 0x0a7d8c),
    ("Pd", 0x006985),
    ("Ag", 0xc0c0c0),
    ("Cd", 0xffd98f),
    ("In", 0xa67573),
    ("Sn", 0x668080),
    ("Sb", 0x9e63b5),
    ("Te", 0xd47a00),
    ("I", 0x940094),
    ("Xe", 0x429eb0),
    ("Cs", 0x57178f),
    ("Ba", 0x00c900),
    ("W", 0x2194d6),
    ("Pt", 0xd0d0e0),
    ("Au", 0xffd123),
    ("Hg", 0xb8b8d0),
    ("Tl", 0xa6544d),
    ("Pb", 0x575961),
    ("Bi", 0x9e4fb5),
    ("U", 0x008fff),
];

/// The CPK colour of the element `symbol`, [`FALLBACK_COLOR`] for one
/// [`CPK`] does not list.
fn cpk_color(symbol: &str) -> Rgb {
    let hex = CPK
        .iter()
        .find(|(s, _)| s.eq_ignore_ascii_case(symbol))
        .map_or(FALLBACK_COLOR, |&(_, c)| c);
    let channel = |shift: u32| ((hex >> shift) & 0xff) as f32 / 255.0;
    Rgb::new(channel(16), channel(8), channel(0))
}

/// The view across the image's shorter side, in degrees: a moderate
/// telephoto, so that near atoms are not much larger than far ones.
const FIELD_OF_VIEW: f32 = 40.0;

/// The share of the image's width and height left free on each side.
const MARGIN: f32 = 0.05;

/// The scene of the molecule at `path`: its atoms (see [`load_atoms`])
/// seen along `+z` by a 1024 x 1024 camera that frames them
/// ([`framing_camera`]), lit from the upper left and in front, on a dark
/// background.
///
/// # Errors
/// As [`load_atoms`], and atoms so far apart that no camera within
/// `f32`'s range frames them.
pub fn load(path: &Path) -> Result<crate::HostScene, Error> {
    let spheres = load_atoms(path)?;
    let camera = framing_camera(&spheres, SIZE, SIZE).ok_or_else(|| Error::Molecule {
        path: path.to_owned(),
        message: "the atoms lie too far apart to frame: the eye would be beyond f32's range"
            .to_owned(),
    })?;
    let mut scene = crate::HostScene::with_spheres(camera, Vec3::new(-1.0, -1.5, -2.0), spheres);
    scene.ambient = spherecast_core::Ambient {
        ambient: 0.6,
        surface_ambient: 0.5,
    };
    scene.background = Some(spherecast_core::Rgb::new(0.05, 0.05, 0.08));
    Ok(scene)
}

/// The image side of a molecule's scene.
const SIZE: u32 = 1024;

/// A camera of `width x height` pixels that frames all of `spheres`: no
/// pan or tilt (the eye on the structure's -z side, looking along +z),
/// the eye across from the centre of the spheres' bounding box, a
/// 40-degree view across the shorter side, and the eye back just far
/// enough ([`crate::fit::fit`]) that every sphere is inside the image
/// with 5 % of its width and height free on each side.
///
/// No spheres give a camera at `(0, 0, -10)`. The size is taken as given
/// (a zero width or height gives a focal length of 0, which a frame
/// rejects). `None` where no eye within `f32`'s range frames them
/// ([`crate::fit::fit`]).
pub fn framing_camera(spheres: &[Sphere], width: u32, height: u32) -> Option<Camera> {
    let shorter = width.min(height) as f32;
    let focal_length = shorter / 2.0 / (FIELD_OF_VIEW / 2.0).to_radians().tan();
    let start = if spheres.is_empty() {
        Vec3::new(0.0, 0.0, -10.0)
    } else {
        let (lo, hi) = spheres
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s.center - s.radius), hi.max(s.center + s.radius))
            });
        // Halved first: the sum of two coordinates near 3e38 overflows.
        let centre = lo * 0.5 + hi * 0.5;
        // In front of every sphere, then back as far as the view needs.
        Vec3::new(centre.x, centre.y, lo.z)
    };
    // Fitting with a longer focal length (a narrower view) leaves the
    // margin free around the spheres at the true one.
    let narrow = Camera::new(start, focal_length / (1.0 - 2.0 * MARGIN), width, height);
    let eye = crate::fit::fit(&narrow, spheres)?.eye;
    Some(Camera::new(eye, focal_length, width, height))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Five atoms of an alanine, in PDB's fixed columns.
    const ALANINE: &str = "\
ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N
ATOM      2  CA  ALA A   1      11.639   6.071  -5.147  1.00  0.00           C
ATOM      3  C   ALA A   1      13.159   5.948  -5.152  1.00  0.00           C
ATOM      4  O   ALA A   1      13.729   5.340  -6.083  1.00  0.00           O
ATOM      5  CB  ALA A   1      11.200   7.300  -4.400  1.00  0.00           C
END
";

    const WATER: &str = "3\nwater\nO 0 0 0\nH 0.76 0.59 0\nh -0.76 0.59 0 extra columns\n";

    /// `text` written as `name` in a new folder.
    fn file(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    /// The error message for `text` as `name`, with the folder taken off.
    fn error(name: &str, text: &str) -> String {
        let (dir, path) = file(name, text);
        let e = load_atoms(&path)
            .err()
            .unwrap_or_else(|| panic!("{name} loaded"));
        assert!(matches!(e, Error::Molecule { .. }), "{e:?}");
        let message = e.to_string();
        assert!(!message.contains('\n'), "{message}");
        message.replacen(&format!("{}/", dir.path().display()), "", 1)
    }

    fn rgb(hex: u32) -> Rgb {
        cpk_color(CPK.iter().find(|(_, c)| *c == hex).unwrap().0)
    }

    #[test]
    fn molecule_files_are_known_by_extension_in_any_case() {
        for name in [
            "a.pdb",
            "A.PDB",
            "b.ent",
            "c.cif",
            "d.mmCIF",
            "e.Xyz",
            "dir.x/f.pdb",
        ] {
            assert!(is_molecule(Path::new(name)), "{name}");
        }
        for name in ["a.csv", "pdb", "a.pdb.gz", "a.toml", "xyz/", "a."] {
            assert!(!is_molecule(Path::new(name)), "{name}");
        }
    }

    #[test]
    fn a_pdb_file_gives_a_sphere_per_atom() {
        let (_dir, path) = file("ala.pdb", ALANINE);
        let spheres = load_atoms(&path).unwrap();
        let radii: Vec<f32> = spheres.iter().map(|s| s.radius).collect();
        assert_eq!(radii, [1.55, 1.70, 1.70, 1.52, 1.70]);
        assert_eq!(spheres[0].center, Vec3::new(11.104, 6.134, -6.504));
        assert_eq!(spheres[3].center, Vec3::new(13.729, 5.340, -6.083));
        let colours: Vec<Rgb> = spheres.iter().map(|s| s.material.color).collect();
        let (n, c, o) = (rgb(0x3050f8), rgb(0x909090), rgb(0xff0d0d));
        assert_eq!(colours, [n, c, c, o, c]);
        assert_eq!(
            n,
            Rgb::new(
                0x30 as f32 / 255.0,
                0x50 as f32 / 255.0,
                0xf8 as f32 / 255.0
            )
        );
        for (i, s) in spheres.iter().enumerate() {
            assert_eq!(s.material, SURFACE.with_color(s.material.color));
            s.validate(i).unwrap();
        }
        // The `.ent` extension is PDB too.
        let (_dir, ent) = file("ala.ENT", ALANINE);
        assert_eq!(load_atoms(&ent).unwrap(), spheres);
    }

    #[test]
    fn short_pdb_lines_and_blank_elements_are_read_by_the_format_s_rule() {
        // The alanine cut after the coordinates, the occupancy and the B
        // factor, and without its element columns: the same atoms, and
        // the alpha carbon `CA` still a carbon.
        let want = {
            let (_dir, path) = file("ala.pdb", ALANINE);
            load_atoms(&path).unwrap()
        };
        for width in [54, 60, 66, 76] {
            let cut: String = ALANINE
                .lines()
                .map(|l| format!("{}\n", &l[..l.len().min(width)]))
                .collect();
            let (_dir, path) = file("cut.pdb", &cut);
            assert_eq!(load_atoms(&path).unwrap(), want, "{width} columns");
        }
        let hetero = [
            (
                "HETATM    1 CA    CA A 101       1.000   2.000   3.000",
                "Ca",
            ),
            (
                "HETATM    2 FE   HEM A 102       1.000   2.000   3.000",
                "Fe",
            ),
            (
                "HETATM    3  C1  HEM A 102       1.000   2.000   3.000",
                "C",
            ),
            (
                "HETATM    4 HO5' DG  A 103       1.000   2.000   3.000",
                "H",
            ),
            (
                "HETATM    5 1HB2 LIG A 104       1.000   2.000   3.000",
                "H",
            ),
            (
                "HETATM    6  O   HOH A 105       1.000   2.000   3.000",
                "O",
            ),
            (
                "ATOM      7 HG11 VAL A   1       1.000   2.000   3.000",
                "H",
            ),
            (
                "ATOM      8  SG  CYS A   2       1.000   2.000   3.000",
                "S",
            ),
        ];
        let text: String = hetero.iter().map(|(l, _)| format!("{l}\n")).collect();
        let (_dir, path) = file("het.pdb", &text);
        let radii: Vec<f32> = load_atoms(&path)
            .unwrap()
            .iter()
            .map(|s| s.radius)
            .collect();
        let want: Vec<f32> = hetero.iter().map(|(_, e)| vdw_radius(e)).collect();
        assert_eq!(radii, want);
        // Deuterium is drawn as hydrogen, in PDB and XYZ files.
        let heavy =
            "ATOM      1  D   HOH A   1       1.000   2.000   3.000  1.00  0.00           D\n";
        let (_dir, path) = file("d.pdb", heavy);
        assert_eq!(load_atoms(&path).unwrap()[0].radius, 1.20);
        let (_dir, path) = file("d.xyz", "2\n\nd 0 0 0\nT 1 1 1\n");
        let radii: Vec<f32> = load_atoms(&path)
            .unwrap()
            .iter()
            .map(|s| s.radius)
            .collect();
        assert_eq!(radii, [1.20, 1.20]);
        // Given element columns win over the name.
        let given =
            "HETATM    1 CA    CA A 101       1.000   2.000   3.000  1.00  0.00           C\n";
        let (_dir, path) = file("given.pdb", given);
        assert_eq!(load_atoms(&path).unwrap()[0].radius, 1.70);
    }

    #[test]
    fn only_the_first_model_is_read() {
        let atom = |serial: u32, x: f32| {
            format!(
                "ATOM  {serial:>5}  O   HOH A   1    {x:>8.3}   0.000   0.000  1.00  0.00           O\n"
            )
        };
        let text = format!(
            "MODEL        1\n{}{}ENDMDL\nMODEL        2\n{}{}ENDMDL\nEND\n",
            atom(1, 1.0),
            atom(2, 5.0),
            atom(1, 2.0),
            atom(2, 6.0)
        );
        let (_dir, path) = file("two.pdb", &text);
        let xs: Vec<f32> = load_atoms(&path)
            .unwrap()
            .iter()
            .map(|s| s.center.x)
            .collect();
        assert_eq!(xs, [1.0, 5.0]);
    }

    #[test]
    fn an_mmcif_file_gives_its_atoms() {
        let text = "\
data_water
loop_
_atom_site.group_PDB
_atom_site.id
_atom_site.type_symbol
_atom_site.label_atom_id
_atom_site.label_alt_id
_atom_site.label_comp_id
_atom_site.label_asym_id
_atom_site.label_entity_id
_atom_site.label_seq_id
_atom_site.pdbx_PDB_ins_code
_atom_site.Cartn_x
_atom_site.Cartn_y
_atom_site.Cartn_z
_atom_site.occupancy
_atom_site.B_iso_or_equiv
_atom_site.pdbx_formal_charge
_atom_site.auth_seq_id
_atom_site.auth_comp_id
_atom_site.auth_asym_id
_atom_site.auth_atom_id
_atom_site.pdbx_PDB_model_num
HETATM 1 O O  . HOH A 1 . ? 0.000 0.000 0.000 1.00 0.00 ? 1 HOH A O  1
HETATM 2 H H1 . HOH A 1 . ? 0.760 0.590 0.000 1.00 0.00 ? 1 HOH A H1 1
HETATM 3 H H2 . HOH A 1 . ? -0.760 0.590 0.000 1.00 0.00 ? 1 HOH A H2 1
";
        let (_dir, path) = file("water.cif", text);
        let spheres = load_atoms(&path).unwrap();
        let radii: Vec<f32> = spheres.iter().map(|s| s.radius).collect();
        assert_eq!(radii, [1.52, 1.20, 1.20]);
        assert_eq!(spheres[2].center, Vec3::new(-0.76, 0.59, 0.0));
    }

    #[test]
    fn a_byte_order_mark_is_not_part_of_the_file() {
        for (name, text) in [("water.xyz", WATER), ("ala.pdb", ALANINE)] {
            let (_dir, plain) = file(name, text);
            let (_dir2, marked) = file(name, &format!("\u{feff}{text}"));
            let (a, b) = (load_atoms(&plain).unwrap(), load_atoms(&marked).unwrap());
            assert_eq!(a.len(), b.len(), "{name}");
            assert!(
                a.iter().zip(&b).all(|(a, b)| a.center == b.center),
                "{name}"
            );
        }
    }

    #[test]
    fn an_xyz_file_gives_a_sphere_per_atom() {
        let (_dir, path) = file("water.xyz", WATER);
        let spheres = load_atoms(&path).unwrap();
        assert_eq!(spheres.len(), 3);
        assert_eq!(spheres[1].center, Vec3::new(0.76, 0.59, 0.0));
        assert_eq!(
            spheres.iter().map(|s| s.radius).collect::<Vec<_>>(),
            [1.52, 1.20, 1.20]
        );
        assert_eq!(spheres[2].material.color, Rgb::WHITE);
        // Atomic numbers for symbols, and a second frame ignored.
        let (_dir, path) = file("n.xyz", "2\n\n7 0 0 0\n26 1 2 3\n1\nnext\nC 9 9 9\n");
        let spheres = load_atoms(&path).unwrap();
        assert_eq!(spheres.len(), 2);
        assert_eq!(spheres[0].radius, 1.55);
        // Iron: no Bondi radius, the fallback; Jmol's colour.
        assert_eq!(spheres[1].radius, FALLBACK_RADIUS);
        assert_eq!(spheres[1].material.color, rgb(0xe06633));
    }

    #[test]
    fn bad_xyz_files_are_one_line() {
        let cases = [
            ("", "e.xyz: line 1: no atom count"),
            ("\n\n", "e.xyz: line 1: no atom count"),
            ("three\nc\n", "e.xyz: line 1: `three` is not an atom count"),
            ("0\nnone\n", "e.xyz: the file holds no atoms"),
            (
                "2\n",
                "e.xyz: truncated: the comment line (line 2) is missing",
            ),
            (
                "3\nwater\nO 0 0 0\nH 0.76 0.59 0\n",
                "e.xyz: truncated: 3 atoms announced on line 1, 2 found (line 5 is missing)",
            ),
            (
                "1\nc\nO 0 zero 0\n",
                "e.xyz: line 3: the y coordinate `zero` is not a number",
            ),
            ("1\nc\nXx 0 0 0\n", "e.xyz: line 3: unknown element `Xx`"),
            ("1\nc\n0 0 0 0\n", "e.xyz: line 3: unknown element `0`"),
            ("1\nc\n\n", "e.xyz: line 3: no atom on the line"),
            (
                "1\nc\nO 0 0\n",
                "e.xyz: line 3: the z coordinate is missing",
            ),
            (
                "1\nc\nO 0 0 NaN\n",
                "e.xyz: line 3: the z coordinate `NaN` is not a finite number",
            ),
            (
                "1\nc\nO 0 1e39 0\n",
                "e.xyz: line 3: the y coordinate `1e39` is not a finite number",
            ),
            (
                "\u{0}\u{1}binary",
                "e.xyz: line 1: `\\0\\u{1}binary` is not an atom count",
            ),
        ];
        for (text, want) in cases {
            let got = error("e.xyz", text);
            assert!(got.starts_with(want), "{text:?}:\n got {got}\nwant {want}");
        }
    }

    #[test]
    fn bad_pdb_and_mmcif_files_are_one_line() {
        // A truncated atom line: pdbtbx's message, on one line.
        let truncated = format!("{}\n", &ALANINE.lines().next().unwrap()[..40]);
        let got = error("short.pdb", &truncated);
        assert!(
            got.starts_with("short.pdb: line 1: Line too short"),
            "{got}"
        );
        // Nothing that is a structure, and nothing at all.
        for (name, text, want) in [
            ("empty.pdb", "", "empty.pdb: the file holds no atoms"),
            (
                "noise.pdb",
                "hello world\nthis is not a structure\n",
                "noise.pdb: the file holds no atoms",
            ),
            ("empty.cif", "", "empty.cif: line 1: Data Block not opened"),
            (
                "noise.cif",
                "data_x\n_loop\n???\n",
                "noise.cif: line 3: No valid DataItem",
            ),
        ] {
            let got = error(name, text);
            assert!(got.starts_with(want), "{got}");
        }
        // A file cut inside or right after an atom line's record name, or
        // inside its coordinates, after a HEADER shorter than the format's
        // 66 columns (which the loose checks let through): the cut line is
        // named, not the HEADER. A bare `ATOM` had been read as no atom.
        let atom = ALANINE.lines().next().unwrap();
        for (cut, ends) in [(6, 6), (4, 4), (25, 25), (50, 50)] {
            let text = format!("HEADER    ALANINE\n{atom}\n{}\n", &atom[..cut]);
            let got = error("cut.pdb", &text);
            let want = format!(
                "cut.pdb: line 3: Line too short: the ATOM record ends at column {ends}, \
                 before its coordinates end (column 54)"
            );
            assert_eq!(got, want, "{text:?}");
        }
        // Not a number where a coordinate is, after such a HEADER: pdbtbx's
        // error of that line, not its warning of the HEADER.
        let bad_number = atom.replacen("11.104", "11.1x4", 1);
        let got = error("x.pdb", &format!("HEADER    ALANINE\n{bad_number}\n"));
        assert!(got.starts_with("x.pdb: line 2: "), "{got}");
        // A line on which pdbtbx 0.12 panics (its residue name `expect`ed):
        // a whole one with a blank residue name. (A short `ATOM` line did
        // too, before the check above.)
        assert!(
            error("garbage.pdb", "garbage\nATOM  xx\n").starts_with(
                "garbage.pdb: line 2: Line too short: the ATOM record ends at column 8,"
            )
        );
        let blank_residue =
            "ATOM      1  N       A   1      11.104   6.134  -6.504  1.00  0.00           N\n";
        let got = error("blank.pdb", blank_residue);
        assert!(
            got.starts_with("blank.pdb: not a structure pdbtbx can read (it gave up: "),
            "{got}"
        );
        // Whatever the panic says, the error is one line.
        let two_lines = without_panics(|| -> u8 { panic!("first\n  second") });
        assert_eq!(
            two_lines,
            Err("not a structure pdbtbx can read (it gave up: first second)".to_owned())
        );
        assert_eq!(without_panics(|| 7), Ok(7));
        // An element nobody knows, neither in columns 77-78 nor the name.
        let unknown =
            "ATOM      1  QQ  ALA A   1      11.104   6.134  -6.504  1.00  0.00           QQ\n";
        let got = error("q.pdb", unknown);
        assert_eq!(
            got,
            "q.pdb: atom 1 (`QQ`): no known element (from its element field or its name)"
        );
        // A file that cannot be opened.
        let dir = tempfile::tempdir().unwrap();
        let e = load_atoms(&dir.path().join("none.pdb"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("none.pdb: cannot open: "), "{e}");
        // Not a molecule's extension.
        let e = load_atoms(Path::new("atoms.csv")).unwrap_err().to_string();
        assert!(e.starts_with("atoms.csv: not a molecule file"), "{e}");
    }

    #[test]
    fn the_tables_are_sound() {
        // Every symbol is an element, once; every value in range.
        for table in [
            BONDI.iter().map(|(s, _)| *s).collect::<Vec<_>>(),
            CPK.iter().map(|(s, _)| *s).collect(),
        ] {
            for (k, s) in table.iter().enumerate() {
                assert!(pdbtbx::Element::from_symbol(s).is_some(), "{s}");
                assert!(!table[..k].contains(s), "{s} twice");
            }
        }
        assert!(BONDI.iter().all(|(_, r)| (1.0..3.5).contains(r)));
        assert!(CPK.iter().all(|(_, c)| *c <= 0xffffff));
        // pdbtbx writes symbols in upper case; the look-up takes any.
        assert_eq!(vdw_radius("CL"), 1.75);
        assert_eq!(vdw_radius("cl"), 1.75);
        assert_eq!(cpk_color("FE"), rgb(0xe06633));
        assert_eq!(cpk_color("Og"), cpk_color("unknown"));
    }

    /// An alanine-sized blob, off the origin and flat in z.
    fn blob() -> Vec<Sphere> {
        (0..50)
            .map(|k| {
                let c = Vec3::new(
                    k as f32 * 0.9 - 20.0,
                    (k % 7) as f32 + 40.0,
                    (k % 5) as f32 * 2.0 - 100.0,
                );
                Sphere::new(c, 1.7, SURFACE)
            })
            .collect()
    }

    #[test]
    fn the_framing_camera_holds_every_atom_with_a_margin() {
        for (w, h) in [(256, 256), (640, 200), (90, 300)] {
            let spheres = blob();
            let camera = framing_camera(&spheres, w, h).unwrap();
            assert_eq!((camera.pan, camera.tilt), (0.0, 0.0));
            assert_eq!((camera.width, camera.height), (w, h));
            let shorter = w.min(h) as f32;
            let fov = 2.0 * (shorter / 2.0 / camera.focal_length).atan().to_degrees();
            assert!((fov - FIELD_OF_VIEW).abs() < 1e-3, "{fov}");
            // Across from the blob's centre, in front of it along +z.
            assert!((camera.eye.x - (-20.0 + 49.0 * 0.9 / 2.0)).abs() < 1e-4);
            assert!((camera.eye.y - 43.0).abs() < 1e-4);
            assert!(camera.eye.z < -100.0 - 1.7);
            // Every atom inside: fitting does not move the eye...
            assert_eq!(crate::fit::fit(&camera, &spheres), Some(camera));
            // ... even with the margin taken off, just...
            let mut tight = camera;
            tight.focal_length /= 1.0 - 2.0 * MARGIN;
            assert_eq!(crate::fit::fit(&tight, &spheres).unwrap().eye, camera.eye);
            // ... but a little more than the margin, and it must.
            tight.focal_length *= 1.001;
            assert!(crate::fit::fit(&tight, &spheres).unwrap().eye.z < camera.eye.z);
        }
        let none = framing_camera(&[], 10, 10).unwrap();
        assert_eq!(none.eye, Vec3::new(0.0, 0.0, -10.0));
    }

    #[test]
    fn a_loaded_molecule_is_framed() {
        let (_dir, path) = file("ala.pdb", ALANINE);
        let spheres = load_atoms(&path).unwrap();
        let camera = framing_camera(&spheres, 320, 240).unwrap();
        assert_eq!(crate::fit::fit(&camera, &spheres), Some(camera));
        assert!(camera.eye.z < -6.504 - 1.55);
    }
}
