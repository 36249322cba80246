//! The .gmap format: round trip, and a clear error for every kind of damage.

use crate::common::{all_maps, random_params, random_part};
use gaitmap::backend::Reference;
use gaitmap::generate::{generate, Request};
use gaitmap::index::MapId;
use gaitmap::model::{Object, Physics, Problem};
use gaitmap::store::{npy, MapFile, Output};
use gaitmap::Error;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn small_file(dir: &Path) -> (PathBuf, gaitmap::model::ContactSet, gaitmap::model::Params) {
    let mut rng = fastrand::Rng::with_seed(5);
    let contacts = random_part(&mut rng, 20, 4.0);
    let mut params = random_params(&mut rng, true, true);
    params.radius = 4.0;
    let path = dir.join("m.gmap");
    let object = Object::Plane(contacts.clone());
    let req = Request { object: &object, physics: Physics::Plane(params), fingers: 3, shape: None, origin: None };
    generate(&req, &Reference, &Output::new(&path, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false)).unwrap();
    (path, contacts, params)
}

#[test]
fn round_trip_is_exact_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (path, contacts, params) = small_file(dir.path());
    let file = MapFile::open(&path, true).unwrap();
    let maps = all_maps(&Problem::new(&contacts, params), 3);
    for (id, words) in &maps {
        assert_eq!(file.map(*id).unwrap().words, &words[..], "{id}");
    }
    assert_eq!(file.meta().planar("test").unwrap().contacts.to_set(), contacts);
    assert_eq!(file.meta().params, Physics::Plane(params));
    // Same input ⇒ byte-identical file.
    let again = dir.path().join("again.gmap");
    let object = Object::Plane(contacts.clone());
    let req = Request { object: &object, physics: Physics::Plane(params), fingers: 3, shape: None, origin: None };
    generate(&req, &Reference, &Output::new(&again, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false)).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), std::fs::read(&again).unwrap());
    // No temporary files are left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

fn open_err(bytes: &[u8], dir: &Path) -> String {
    let p = dir.join("bad.gmap");
    std::fs::write(&p, bytes).unwrap();
    match MapFile::open(&p, true) {
        Ok(_) => String::new(),
        Err(e) => {
            assert!(matches!(e, Error::Format { .. }), "{e:?}");
            let msg = e.to_string();
            assert!(msg.contains("bad.gmap"), "message does not name the file: {msg}");
            msg
        }
    }
}

#[test]
fn every_flipped_byte_is_detected() {
    let dir = tempfile::tempdir().unwrap();
    let (path, ..) = small_file(dir.path());
    let good = std::fs::read(&path).unwrap();
    for i in 0..good.len() {
        let mut bad = good.clone();
        bad[i] ^= 0x10;
        let msg = open_err(&bad, dir.path());
        assert!(!msg.is_empty(), "flipping byte {i} of {} went unnoticed", good.len());
    }
}

#[test]
fn truncation_magic_and_version_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let (path, ..) = small_file(dir.path());
    let good = std::fs::read(&path).unwrap();
    for cut in [0, 10, 63, 64, 200, good.len() / 2, good.len() - 1] {
        let msg = open_err(&good[..cut], dir.path());
        assert!(msg.contains("truncated"), "cut at {cut}: {msg}");
    }
    let mut bad = good.clone();
    bad[0] = b'X';
    assert!(open_err(&bad, dir.path()).contains("not a gaitmap map file"));
    // A flipped version byte is corruption (the header checksum says so); a real newer file
    // (consistent checksum) asks for an upgrade.
    let mut flipped = good.clone();
    flipped[8..12].copy_from_slice(&2u32.to_le_bytes());
    let msg = open_err(&flipped, dir.path());
    assert!(msg.contains("corrupted header") && !msg.contains("upgrade"), "{msg}");
    let mut future = flipped.clone();
    let word = |at: usize| u64::from_le_bytes(future[at..at + 8].try_into().unwrap()) as usize;
    let table_end = word(32) + 48 * u32::from_le_bytes(future[12..16].try_into().unwrap()) as usize;
    future[48..52].fill(0);
    let crc = crc32fast::hash(&future[..table_end]);
    future[48..52].copy_from_slice(&crc.to_le_bytes());
    assert!(open_err(&future, dir.path()).contains("upgrade gaitmap"));
    let mut longer = good.clone();
    longer.push(0);
    assert!(open_err(&longer, dir.path()).contains("unexpected bytes"));
}

#[test]
fn npy_export_writes_words_and_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let (path, ..) = small_file(dir.path());
    let file = MapFile::open(&path, true).unwrap();
    let out = dir.path().join("npy");
    npy::export(&file, &out, false, &AtomicBool::new(false)).unwrap();
    let m3 = std::fs::read(out.join("M3.npy")).unwrap();
    assert_eq!(&m3[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([m3[8], m3[9]]) as usize;
    let header = std::str::from_utf8(&m3[10..10 + header_len]).unwrap();
    assert!(header.contains("'<u4'"), "{header}");
    let words: &[u8] = bytemuck::cast_slice(file.map(MapId::m(3)).unwrap().words);
    assert_eq!(&m3[10 + header_len..], words);
    let meta: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["maps"]["M3"]["bit_count"], 1140);
    assert_eq!(meta["meta"]["n"], 20);
}
