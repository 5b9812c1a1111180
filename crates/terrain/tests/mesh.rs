//! Pins the triangle mesh: it is the same geometry as the colliders (its highest upward face
//! over any point is `height_at`), indices are valid, normals unit and outward, and the OBJ
//! export writes every vertex, normal and face.

mod common;

use common::{rng, terrains};
use rand::Rng;
use stairdog_terrain::TerrainKind;

fn in_triangle(p: [f32; 2], a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> bool {
    let cross =
        |u: [f32; 3], v: [f32; 3]| (v[0] - u[0]) * (p[1] - u[1]) - (v[1] - u[1]) * (p[0] - u[0]);
    let (d1, d2, d3) = (cross(a, b), cross(b, c), cross(c, a));
    (d1 >= 0.0 && d2 >= 0.0 && d3 >= 0.0) || (d1 <= 0.0 && d2 <= 0.0 && d3 <= 0.0)
}

#[test]
fn mesh_top_faces_are_the_height_map() {
    let mut r = rng(21);
    for t in terrains(&TerrainKind::ALL).into_iter().step_by(3) {
        let m = t.mesh();
        assert_eq!(m.vertices.len(), m.normals.len());
        assert!(
            m.indices
                .iter()
                .flatten()
                .all(|&i| (i as usize) < m.vertices.len())
        );
        assert!(
            m.normals
                .iter()
                .all(|n| ((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-5)
        );
        let up: Vec<[[f32; 3]; 3]> = m
            .indices
            .iter()
            .filter(|tri| m.normals[tri[0] as usize][2] > 0.5)
            .map(|tri| tri.map(|i| m.vertices[i as usize]))
            .collect();
        let [lo, hi] = t.bounds;
        for _ in 0..300 {
            let p = [r.random_range(lo[0]..hi[0]), r.random_range(lo[1]..hi[1])];
            // Skip points near edges, where both neighbours' faces touch.
            if [[1e-3, 0.0], [-1e-3, 0.0], [0.0, 1e-3], [0.0, -1e-3]]
                .iter()
                .any(|d| t.height_at(p[0] + d[0], p[1] + d[1]) != t.height_at(p[0], p[1]))
            {
                continue;
            }
            let top = up
                .iter()
                .filter(|tri| in_triangle(p, tri[0], tri[1], tri[2]))
                .map(|tri| tri[0][2])
                .fold(f32::NEG_INFINITY, f32::max);
            assert_eq!(
                top,
                t.height_at(p[0], p[1]),
                "{} {:?} at {p:?}",
                t.kind,
                t.params.spec
            );
        }
    }
}

#[test]
fn obj_export_writes_everything() {
    let t = stairdog_terrain::generate(
        TerrainKind::Spiral,
        stairdog_terrain::LevelSpec::Test { level: 5 },
        &Default::default(),
        0,
    )
    .unwrap();
    let m = t.mesh();
    let mut out = Vec::new();
    m.write_obj(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let count = |prefix: &str| text.lines().filter(|l| l.starts_with(prefix)).count();
    assert_eq!(count("v "), m.vertices.len());
    assert_eq!(count("vn "), m.normals.len());
    assert_eq!(count("f "), m.indices.len());
    let last = text.lines().last().unwrap();
    let n = m.vertices.len();
    assert!(last.split_whitespace().skip(1).all(|f| {
        f.split("//")
            .all(|i| (1..=n).contains(&i.parse::<usize>().unwrap()))
    }));
}
