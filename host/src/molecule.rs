//! Molecules as scenes: a sphere per atom at its van der Waals radius, in
//! its CPK colour, with a camera that frames the whole structure.
//!
//! PDB and mmCIF files are read with [`pdbtbx`] (the first model only);
//! XYZ files (an atom count, a comment line, then `element x y z` lines)
//! with the small reader here, the format being four columns. A file that
//! cannot be read, is truncated or holds no atoms is one
//! [`Error::Molecule`] line.

use std::path::Path;

use spherecast_core::{Camera, Material, Rgb, Sphere, Vec3};

use crate::{Error, HostScene};

/// The image side of a molecule's scene.
const SIZE: u32 = 1024;

/// Whether `path` names a molecule file by its extension (`.pdb`, `.ent`,
/// `.cif`, `.mmcif`, `.xyz`, any case).
pub fn is_molecule(path: &Path) -> bool {
    kind(path).is_some()
}

#[derive(Clone, Copy, PartialEq)]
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

/// An atom: its element symbol and position (Ångström).
struct Atom {
    element: String,
    position: Vec3,
}

/// Reads the molecule at `path` into a scene framing it.
///
/// # Errors
/// [`Error::Molecule`] for a file that cannot be read, is not a
/// structure, is truncated or has no atoms.
pub fn load(path: &Path) -> Result<HostScene, Error> {
    let fail = |message: String| Error::Molecule {
        path: path.to_owned(),
        message,
    };
    let atoms = match kind(path) {
        Some(Kind::Xyz) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
            read_xyz(&text).map_err(fail)?
        }
        Some(k) => read_pdbtbx(path, k).map_err(fail)?,
        None => return Err(fail("not a .pdb, .cif or .xyz file".into())),
    };
    if atoms.is_empty() {
        return Err(fail("the file has no atoms".into()));
    }
    Ok(scene_of(&atoms))
}

fn read_pdbtbx(path: &Path, kind: Kind) -> Result<Vec<Atom>, String> {
    let name = path.to_str().ok_or("the path is not UTF-8")?;
    let mut options = pdbtbx::ReadOptions::new();
    options
        .set_format(match kind {
            Kind::Mmcif => pdbtbx::Format::Mmcif,
            _ => pdbtbx::Format::Pdb,
        })
        .set_level(pdbtbx::StrictnessLevel::Loose)
        .set_only_first_model(true);
    let (pdb, _warnings) = options.read(name).map_err(|errors| {
        let first = errors
            .iter()
            .find(|e| e.level() == pdbtbx::ErrorLevel::BreakingError)
            .or(errors.first());
        match first {
            Some(e) => squash(&format!(
                "{}: {}",
                e.short_description(),
                e.long_description()
            )),
            None => "not a readable structure".to_owned(),
        }
    })?;
    let mut atoms = Vec::with_capacity(pdb.atom_count());
    for atom in pdb.atoms() {
        let (x, y, z) = atom.pos();
        let position = Vec3::new(x as f32, y as f32, z as f32);
        if !position.is_finite() {
            return Err(format!(
                "atom {} has a position that is not finite",
                atom.serial_number()
            ));
        }
        let element = atom
            .element()
            .map(|e| e.symbol().to_owned())
            .unwrap_or_else(|| {
                atom.name()
                    .chars()
                    .filter(char::is_ascii_alphabetic)
                    .take(1)
                    .collect()
            });
        atoms.push(Atom { element, position });
    }
    Ok(atoms)
}

/// One line, whatever the library's message holds.
fn squash(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The XYZ format: a count, a comment line, then `count` lines of an
/// element symbol and three coordinates (more columns are ignored).
fn read_xyz(text: &str) -> Result<Vec<Atom>, String> {
    let mut lines = text.lines();
    let count = lines
        .next()
        .map(str::trim)
        .and_then(|c| c.parse::<usize>().ok())
        .ok_or("line 1: the atom count must be a whole number")?;
    if count == 0 {
        return Err("line 1: the atom count is 0".into());
    }
    if lines.next().is_none() {
        return Err("truncated: the comment line (line 2) is missing".into());
    }
    let mut atoms = Vec::with_capacity(count.min(1 << 22));
    for k in 0..count {
        let line_no = k + 3;
        let line = lines.next().ok_or_else(|| {
            format!("truncated: line {line_no}: {count} atoms announced, {k} found")
        })?;
        let mut fields = line.split_whitespace();
        let element = fields
            .next()
            .ok_or_else(|| format!("line {line_no}: an empty atom line"))?;
        if element_radius(element).is_none() {
            return Err(format!("line {line_no}: unknown element `{element}`"));
        }
        let mut coordinate = |axis: &str| -> Result<f32, String> {
            let text = fields
                .next()
                .ok_or_else(|| format!("line {line_no}: the {axis} coordinate is missing"))?;
            let v: f32 = text.parse().map_err(|_| {
                format!("line {line_no}: the {axis} coordinate `{text}` is not a number")
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!(
                    "line {line_no}: the {axis} coordinate `{text}` is not finite"
                ))
            }
        };
        let position = Vec3::new(coordinate("x")?, coordinate("y")?, coordinate("z")?);
        atoms.push(Atom {
            element: element.to_owned(),
            position,
        });
    }
    Ok(atoms)
}

/// The scene: each atom a sphere of its van der Waals radius and CPK
/// colour (slightly glossy), the camera on the structure's axis of view
/// (looking along +z) far enough back that a 50-degree view holds it.
fn scene_of(atoms: &[Atom]) -> HostScene {
    let spheres: Vec<Sphere> = atoms
        .iter()
        .map(|a| {
            let radius = element_radius(&a.element).unwrap_or(1.7);
            let material = Material::glossy(1.0, 0.25, 20.0).with_color(element_color(&a.element));
            Sphere::new(a.position, radius, material)
        })
        .collect();
    let (lo, hi) = spheres
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.center - s.radius), hi.max(s.center + s.radius))
        });
    let centre = (lo + hi) * 0.5;
    let reach = spheres
        .iter()
        .map(|s| (s.center - centre).length() + s.radius)
        .fold(1e-3f32, f32::max);
    let half = 25f32.to_radians();
    let distance = reach / half.sin() * 1.02;
    let focal = SIZE as f32 / 2.0 / half.tan();
    let camera = Camera::new(centre - Vec3::new(0.0, 0.0, distance), focal, SIZE, SIZE);
    let mut scene = HostScene::new(camera, Vec3::new(-1.0, -1.5, -2.0));
    scene.ambient.ambient = 0.6;
    scene.background = Some(Rgb::new(0.05, 0.05, 0.08));
    scene.spheres.0 = spheres;
    scene
}

/// Van der Waals radii (Ångström; Bondi 1964, with Rowland and Taylor's
/// hydrogen and common values for the metals), by element symbol (any
/// case); `None` for a symbol that is not an element listed here.
pub fn element_radius(symbol: &str) -> Option<f32> {
    let r = match symbol.to_ascii_uppercase().as_str() {
        "H" => 1.10,
        "HE" => 1.40,
        "C" => 1.70,
        "N" => 1.55,
        "O" => 1.52,
        "F" => 1.47,
        "NE" => 1.54,
        "NA" => 2.27,
        "MG" => 1.73,
        "SI" => 2.10,
        "P" => 1.80,
        "S" => 1.80,
        "CL" => 1.75,
        "AR" => 1.88,
        "K" => 2.75,
        "CA" => 2.31,
        "MN" => 2.05,
        "FE" => 2.04,
        "CO" => 2.00,
        "NI" => 1.63,
        "CU" => 1.40,
        "ZN" => 1.39,
        "SE" => 1.90,
        "BR" => 1.85,
        "I" => 1.98,
        "LI" => 1.82,
        "B" => 1.92,
        "AL" => 1.84,
        "CD" => 1.58,
        "HG" => 1.55,
        "PT" => 1.75,
        "AU" => 1.66,
        "AG" => 1.72,
        "XE" => 2.16,
        "KR" => 2.02,
        _ => return None,
    };
    Some(r)
}

/// CPK colours (the Jmol palette), pink for an element not listed.
pub fn element_color(symbol: &str) -> Rgb {
    let hex: u32 = match symbol.to_ascii_uppercase().as_str() {
        "H" => 0xffffff,
        "C" => 0x909090,
        "N" => 0x3050f8,
        "O" => 0xff0d0d,
        "F" | "CL" => 0x1ff01f,
        "BR" => 0xa62929,
        "I" => 0x940094,
        "P" => 0xff8000,
        "S" => 0xffff30,
        "NA" => 0xab5cf2,
        "MG" => 0x8aff00,
        "CA" => 0x3dff00,
        "K" => 0x8f40d4,
        "FE" => 0xe06633,
        "ZN" => 0x7d80b0,
        "CU" => 0xc88033,
        "MN" => 0x9c7ac7,
        "SE" => 0xffa100,
        _ => 0xff1493,
    };
    let channel = |shift: u32| ((hex >> shift) & 0xff) as f32 / 255.0;
    Rgb::new(channel(16), channel(8), channel(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xyz_files_read_and_fail_in_one_line() {
        let water = "3\nwater\nO 0 0 0\nH 0.76 0.59 0\nH -0.76 0.59 0\n";
        let atoms = read_xyz(water).unwrap();
        assert_eq!(atoms.len(), 3);
        assert_eq!(atoms[1].position, Vec3::new(0.76, 0.59, 0.0));
        for (bad, needle) in [
            ("three\nc\n", "line 1"),
            ("3\nwater\nO 0 0 0\nH 0.76 0.59 0\n", "truncated: line 5"),
            ("1\nc\nO 0 zero 0\n", "`zero` is not a number"),
            ("1\nc\nXx 0 0 0\n", "unknown element `Xx`"),
            ("1\nc\nO 0 0\n", "z coordinate is missing"),
            ("1\nc\nO 0 0 NaN\n", "not finite"),
            ("2\n", "truncated"),
        ] {
            let e = read_xyz(bad).err().unwrap_or_default();
            assert!(e.contains(needle) && !e.contains('\n'), "{bad:?}: {e}");
        }
    }

    #[test]
    fn the_camera_frames_the_molecule() {
        let atoms: Vec<Atom> = (0..50)
            .map(|k| Atom {
                element: ["C", "N", "O", "H"][k % 4].into(),
                position: Vec3::new(k as f32 * 0.9 - 20.0, (k % 7) as f32, (k % 5) as f32 * 2.0),
            })
            .collect();
        let scene = scene_of(&atoms);
        let mut fitted = scene.clone();
        crate::view::fit(&mut fitted);
        // Already inside the view: fitting moves the eye back by at most
        // a little, never forward.
        let back = scene.camera.eye.z - fitted.camera.eye.z;
        assert!(
            (0.0..1e-3 * scene.camera.eye.z.abs()).contains(&back),
            "{back}"
        );
        assert!(!scene.is_grey());
    }
}
