//! Resolution of mesh URIs (`package://`, `file://`, relative paths) against package roots.

use std::path::{Path, PathBuf};

use super::error::LoadError;

/// Resolves a mesh URI of link `link` to an existing file.
///
/// - `package://NAME/REST` → the first `ROOT/NAME/REST` that exists, for ROOT in
///   `package_dirs` (in order); also `ROOT/REST` when ROOT itself is named NAME.
/// - `file:///abs/path` → `/abs/path`.
/// - any other path: absolute as is, relative to `base_dir` (the URDF's folder).
///
/// # Errors
/// [`LoadError::PackageNotFound`] when no root holds the package,
/// [`LoadError::MeshNotFound`] when the resolved file does not exist.
pub fn resolve_mesh_uri(
    uri: &str,
    link: &str,
    base_dir: Option<&Path>,
    package_dirs: &[PathBuf],
) -> Result<PathBuf, LoadError> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, tail) = rest.split_once('/').unwrap_or((rest, ""));
        let mut package_found = None;
        for root in package_dirs {
            let in_root = root.join(package);
            let candidates = [
                Some(in_root.clone()),
                (root.file_name().and_then(|n| n.to_str()) == Some(package)).then(|| root.clone()),
            ];
            for pkg_dir in candidates.into_iter().flatten() {
                if pkg_dir.is_dir() {
                    let path = pkg_dir.join(tail);
                    if path.is_file() {
                        return Ok(path);
                    }
                    package_found.get_or_insert(path);
                }
            }
        }
        return match package_found {
            Some(path) => Err(LoadError::MeshNotFound {
                link: link.to_owned(),
                uri: uri.to_owned(),
                path,
            }),
            None => Err(LoadError::PackageNotFound {
                package: package.to_owned(),
                uri: uri.to_owned(),
                roots: package_dirs.to_vec(),
            }),
        };
    }
    let raw = uri.strip_prefix("file://").unwrap_or(uri);
    let path = Path::new(raw);
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        base_dir.unwrap_or_else(|| Path::new(".")).join(path)
    };
    if path.is_file() {
        Ok(path)
    } else {
        Err(LoadError::MeshNotFound {
            link: link.to_owned(),
            uri: uri.to_owned(),
            path,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_uri_resolves_under_root_and_missing_ones_are_typed_errors() {
        let dir = std::env::temp_dir().join(format!("sqd-pkg-{}", std::process::id()));
        let mesh = dir.join("mypkg/meshes/a.stl");
        std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
        std::fs::write(&mesh, b"solid x\nendsolid x\n").unwrap();
        let roots = vec![PathBuf::from("/nonexistent"), dir.clone()];
        let got = resolve_mesh_uri("package://mypkg/meshes/a.stl", "l", None, &roots).unwrap();
        assert_eq!(got, mesh);
        // The package root itself named after the package also works.
        let got = resolve_mesh_uri(
            "package://mypkg/meshes/a.stl",
            "l",
            None,
            &[dir.join("mypkg")],
        );
        assert_eq!(got.unwrap(), mesh);
        assert!(matches!(
            resolve_mesh_uri("package://other/meshes/a.stl", "l", None, &roots),
            Err(LoadError::PackageNotFound { .. })
        ));
        assert!(matches!(
            resolve_mesh_uri("package://mypkg/meshes/b.stl", "l", None, &roots),
            Err(LoadError::MeshNotFound { .. })
        ));
        let rel = resolve_mesh_uri("meshes/a.stl", "l", Some(&dir.join("mypkg")), &[]).unwrap();
        assert_eq!(rel, mesh);
        std::fs::remove_dir_all(&dir).ok();
    }
}
