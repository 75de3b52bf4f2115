//! Seeded mutation of valid scene, OBJ and MTL files (bytes and lines): loading never
//! panics, and every error names one of the files.

use std::path::Path;

use proptest::prelude::*;
use raster_io::{Memory, load_scene_from};

const TOML: &str = include_str!("data/malformed/good.toml");
const OBJ: &str = "mtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.5\no a\nusemtl m\nf 1 2 3\nf 2 4 3\no b\nusemtl m\nf 1/1 2/1 4/1 3/1\nvt 0 0\nvn 0 0 1\n";
const MTL: &str = "newmtl m\nKa 0.1 0.1 0.1\nKd 0.5 0.5 0.5\nKs 0.2 0.2 0.2\nNs 10\nd 1\nillum 2\n";

#[derive(Debug, Clone)]
enum Mutation {
    SetByte(usize, u8),
    DeleteByte(usize),
    InsertByte(usize, u8),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    ReplaceToken(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::SetByte(i, b)),
        any::<usize>().prop_map(Mutation::DeleteByte),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::InsertByte(i, b)),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (
            any::<usize>(),
            prop::sample::select(vec![
                "nan",
                "inf",
                "-1",
                "0",
                "1e39",
                "",
                "x",
                "99999999999999999999",
                "[",
                "\"",
                "f",
                "v",
                "usemtl"
            ])
        )
            .prop_map(|(i, t)| Mutation::ReplaceToken(i, t)),
    ]
}

fn apply(text: &str, m: &Mutation) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    let n = b.len().max(1);
    let mut lines: Vec<&str> = text.lines().collect();
    let nl = lines.len().max(1);
    match *m {
        Mutation::SetByte(i, v) => b[i % n] = v,
        Mutation::DeleteByte(i) => {
            b.remove(i % n);
        }
        Mutation::InsertByte(i, v) => b.insert(i % n, v),
        Mutation::DeleteLine(i) => {
            lines.remove(i % nl);
            return lines.join("\n").into_bytes();
        }
        Mutation::DuplicateLine(i) => {
            lines.insert(i % nl, lines[i % nl]);
            return lines.join("\n").into_bytes();
        }
        Mutation::SwapLines(x, y) => {
            lines.swap(x % nl, y % nl);
            return lines.join("\n").into_bytes();
        }
        Mutation::ReplaceToken(i, t) => {
            let mut toks: Vec<String> = text.split(' ').map(str::to_owned).collect();
            let k = i % toks.len();
            t.clone_into(&mut toks[k]);
            return toks.join(" ").into_bytes();
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, rng_seed: proptest::test_runner::RngSeed::Fixed(7), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_never_panic(which in 0usize..3, muts in prop::collection::vec(mutation(), 1..4)) {
        let mut files = [TOML.as_bytes().to_vec(), OBJ.as_bytes().to_vec(), MTL.as_bytes().to_vec()];
        for m in &muts {
            let text = String::from_utf8_lossy(&files[which]).into_owned();
            files[which] = apply(&text, m);
        }
        let src = Memory::new().with("s/good.toml", files[0].clone()).with("s/good.obj", files[1].clone()).with("s/good.mtl", files[2].clone());
        let r = std::panic::catch_unwind(|| load_scene_from(&src, Path::new("s/good.toml")));
        prop_assert!(r.is_ok(), "panicked on {:?}", muts);
        if let Err(e) = r.unwrap() {
            let p = e.path.to_string_lossy().into_owned();
            prop_assert!(["s/good.toml", "s/good.obj", "s/good.mtl"].contains(&p.as_str()) || e.message.contains("cannot read"), "error names {}: {}", p, e);
            prop_assert!(!e.message.is_empty());
        }
    }
}
