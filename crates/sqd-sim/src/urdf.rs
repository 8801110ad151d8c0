//! The project's one URDF loader: text or file → parsed [`urdf_rs::Robot`]
//! (urdf-rs 0.9.1, the version rapier3d-urdf 0.36.1 uses, re-exported as
//! [`crate::urdf_rs`]) with every mesh and texture URI resolved to an existing
//! absolute path, plus typed errors that name the offending element.
//!
//! `package://NAME/rest` resolves against the package roots given by the caller:
//! for each root `R`, `R/NAME/rest` and, when `R` itself is named `NAME`,
//! `R/rest`. When no roots are given, the ancestors of the URDF file's folder are
//! the roots (so `models/jvrc_description/urdf/jvrc1.urdf` finds
//! `package://jvrc_description/...` in `models/`). A URI that resolves nowhere
//! is an error, never silently dropped. Relative paths resolve against the URDF
//! file's folder; `file://` is stripped.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// Largest URDF accepted, bytes (16 MiB: far above any real robot description).
pub const MAX_URDF_BYTES: u64 = 16 * 1024 * 1024;

/// Everything that makes a URDF unusable. Each variant names the element.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file cannot be read.
    #[error("cannot read URDF `{path}`: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is larger than [`MAX_URDF_BYTES`].
    #[error("URDF is {size} bytes, more than the {max} accepted")]
    TooLarge {
        /// Size, bytes.
        size: u64,
        /// Limit, bytes.
        max: u64,
    },
    /// The XML does not parse as a URDF (urdf-rs's message).
    #[error("URDF does not parse: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// A joint has a type outside revolute/continuous/prismatic/fixed/floating/planar.
    #[error("joint `{joint}` has unknown type `{kind}`")]
    UnknownJointType {
        /// Joint name.
        joint: String,
        /// The type given.
        kind: String,
    },
    /// A joint type the model cannot represent (floating, planar, prismatic in a leg...).
    #[error("joint `{joint}` has type `{kind}`, which is not supported here")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// The type.
        kind: String,
    },
    /// A moving body (a link and the links welded to it) has no mass and inertia,
    /// or an `<inertial>` lacks `<mass>`/`<inertia>`.
    #[error("link `{link}` has no inertia (no `<inertial>` with mass and inertia)")]
    MissingInertia {
        /// Link name.
        link: String,
    },
    /// A link's mass is negative, or zero while its inertia is not.
    #[error(
        "link `{link}` has mass {mass} kg; it must be > 0 (or 0 with zero inertia for a frame)"
    )]
    NonPositiveMass {
        /// Link name.
        link: String,
        /// The mass, kg.
        mass: f64,
    },
    /// A link's inertia tensor is neither positive definite nor all zero (a
    /// point mass).
    #[error("link `{link}` has an inertia tensor that is not positive definite")]
    InertiaNotPositiveDefinite {
        /// Link name.
        link: String,
    },
    /// A moving body — the root or a movable joint's child, with the links
    /// welded to it by fixed joints — has no positive definite inertia about
    /// its CoM: it is made of point masses only (one, or all on a line), so
    /// nothing resists turning it.
    #[error(
        "link `{link}` and the links welded to it are point masses only (no positive definite inertia about their CoM): give one of them an inertia"
    )]
    NoRotationalInertia {
        /// The body's link (the root or the movable joint's child).
        link: String,
    },
    /// A link's principal moments violate the triangle inequality.
    #[error("link `{link}` has principal moments violating the triangle inequality")]
    InertiaTriangleInequality {
        /// Link name.
        link: String,
    },
    /// A number is NaN or infinite.
    #[error("{element} has a non-finite `{field}`")]
    NonFinite {
        /// `link `NAME`` or `joint `NAME``.
        element: String,
        /// The attribute.
        field: &'static str,
    },
    /// Two links or two joints share a name.
    #[error("duplicate {kind} name `{name}`")]
    DuplicateName {
        /// "link" or "joint".
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint `{joint}` refers to missing link `{link}`")]
    MissingLink {
        /// Joint name.
        joint: String,
        /// The absent link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`")]
    MultipleParents {
        /// Link name.
        link: String,
        /// First parent joint.
        first: String,
        /// Second parent joint.
        second: String,
    },
    /// The joints form a cycle.
    #[error("the kinematic tree has a cycle through link `{link}`")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// More than one link has no parent.
    #[error("the URDF has {} roots ({}); exactly one is needed", roots.len(), roots.join(", "))]
    MultipleRoots {
        /// The parentless links.
        roots: Vec<String>,
    },
    /// The URDF has no links.
    #[error("the URDF has no links")]
    Empty,
    /// A joint's axis is zero.
    #[error("joint `{joint}` has a zero axis")]
    ZeroAxis {
        /// Joint name.
        joint: String,
    },
    /// A revolute joint's limits are not an interval.
    #[error("joint `{joint}` has limits lower = {lower} > upper = {upper}")]
    InvalidLimits {
        /// Joint name.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A `package://` URI matches no package root.
    #[error("`{uri}` is not found under any package root ({})", roots.iter().map(|r| r.display().to_string()).collect::<Vec<_>>().join(", "))]
    PackageNotFound {
        /// The URI.
        uri: String,
        /// The roots searched.
        roots: Vec<PathBuf>,
    },
    /// A mesh or texture file does not exist.
    #[error("`{uri}` resolves to `{path}`, which does not exist")]
    FileNotFound {
        /// The URI as written.
        uri: String,
        /// The resolved path.
        path: PathBuf,
    },
    /// The legs cannot be found or are not 6-revolute-joint chains.
    #[error("legs: {message}")]
    Legs {
        /// What is wrong.
        message: String,
    },
}

/// A parsed URDF with resolved file URIs: the input of both the robot model and
/// the simulator's rapier3d-urdf loader.
#[derive(Debug, Clone)]
pub struct UrdfSource {
    /// The parsed robot (mesh/texture filenames rewritten to absolute paths).
    pub robot: urdf_rs::Robot,
    /// The URDF text as given.
    pub text: String,
    /// The folder of the URDF file (None for text input).
    pub dir: Option<PathBuf>,
    /// The `package://` roots given, made absolute against the working
    /// directory of the load (empty: the ancestors of `dir`).
    pub package_dirs: Vec<PathBuf>,
}

impl UrdfSource {
    /// Reads and parses a URDF file, resolving URIs against `package_dirs`
    /// (or, if empty, the ancestors of the file's folder).
    pub fn from_file(path: &Path, package_dirs: &[PathBuf]) -> Result<Self, UrdfError> {
        let io = |source| UrdfError::Io {
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_URDF_BYTES {
            return Err(UrdfError::TooLarge {
                size,
                max: MAX_URDF_BYTES,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let dir = path
            .canonicalize()
            .ok()
            .and_then(|p| p.parent().map(Path::to_path_buf));
        Self::from_parts(text, dir, package_dirs)
    }

    /// Parses URDF text; relative URIs are an error unless `package_dirs` holds them.
    pub fn from_text(text: &str, package_dirs: &[PathBuf]) -> Result<Self, UrdfError> {
        Self::from_parts(text.to_owned(), None, package_dirs)
    }

    /// Parses URDF text as read from a file in `dir` (relative URIs resolve
    /// against it as in [`Self::from_file`]; `None`: as in [`Self::from_text`]).
    /// With a source's own [`Self::text`], [`Self::dir`] and
    /// [`Self::package_dirs`] it rebuilds that source (as unpickling does)
    /// without reading the file again.
    pub fn from_parts(
        text: String,
        dir: Option<PathBuf>,
        package_dirs: &[PathBuf],
    ) -> Result<Self, UrdfError> {
        if text.len() as u64 > MAX_URDF_BYTES {
            return Err(UrdfError::TooLarge {
                size: text.len() as u64,
                max: MAX_URDF_BYTES,
            });
        }
        // urdf-rs reports schema errors without naming the element: look for the
        // two common ones first.
        diagnose(&text)?;
        let mut robot = urdf_rs::read_from_string(&text).map_err(|e| UrdfError::Parse {
            message: e.to_string(),
        })?;
        // Absolute, so that a source rebuilt from its parts elsewhere (an
        // unpickled robot in a worker with another working directory) resolves
        // the same files; `absolute` fails only for an empty path, kept as given.
        let package_dirs: Vec<PathBuf> = package_dirs
            .iter()
            .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()))
            .collect();
        let roots: Vec<PathBuf> = if package_dirs.is_empty() {
            dir.iter()
                .flat_map(|d| d.ancestors().map(Path::to_path_buf))
                .collect()
        } else {
            package_dirs.clone()
        };
        for link in &mut robot.links {
            let geoms = link
                .visual
                .iter_mut()
                .map(|v| &mut v.geometry)
                .chain(link.collision.iter_mut().map(|c| &mut c.geometry));
            for g in geoms {
                if let urdf_rs::Geometry::Mesh { filename, .. } = g {
                    *filename = resolve_uri(filename, dir.as_deref(), &roots)?
                        .to_string_lossy()
                        .into_owned();
                }
            }
        }
        for m in robot.materials.iter_mut().chain(
            robot
                .links
                .iter_mut()
                .flat_map(|l| l.visual.iter_mut().filter_map(|v| v.material.as_mut())),
        ) {
            if let Some(t) = m.texture.as_mut() {
                if !t.filename.is_empty() {
                    t.filename = resolve_uri(&t.filename, dir.as_deref(), &roots)?
                        .to_string_lossy()
                        .into_owned();
                }
            }
        }
        Ok(Self {
            robot,
            text,
            dir,
            package_dirs,
        })
    }
}

/// Resolves a mesh/texture URI to an existing file (module docs).
pub fn resolve_uri(uri: &str, dir: Option<&Path>, roots: &[PathBuf]) -> Result<PathBuf, UrdfError> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, tail) = rest.split_once('/').unwrap_or((rest, ""));
        for root in roots {
            let nested = root.join(package).join(tail);
            if nested.is_file() {
                return Ok(nested);
            }
            if root.file_name().is_some_and(|n| n == package) {
                let direct = root.join(tail);
                if direct.is_file() {
                    return Ok(direct);
                }
            }
        }
        return Err(UrdfError::PackageNotFound {
            uri: uri.to_owned(),
            roots: roots.to_vec(),
        });
    }
    let plain = uri.strip_prefix("file://").unwrap_or(uri);
    let path = Path::new(plain);
    let path = match (path.is_absolute(), dir) {
        (true, _) => path.to_path_buf(),
        (false, Some(d)) => d.join(path),
        (false, None) => roots
            .iter()
            .map(|r| r.join(path))
            .find(|p| p.is_file())
            .unwrap_or_else(|| path.to_path_buf()),
    };
    if path.is_file() {
        Ok(path)
    } else {
        Err(UrdfError::FileNotFound {
            uri: uri.to_owned(),
            path,
        })
    }
}

/// The joint types of the URDF specification.
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Value of attribute `name` in the text of one start tag.
fn attribute<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    let mut rest = tag;
    while let Some(i) = rest.find(name) {
        let before_ok = i == 0 || rest[..i].ends_with(|c: char| c.is_whitespace());
        let after = rest[i + name.len()..].trim_start();
        if before_ok {
            if let Some(after) = after.strip_prefix('=') {
                let after = after.trim_start();
                let quote = after.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let body = &after[1..];
                    return body.find(quote).map(|end| &body[..end]);
                }
            }
        }
        rest = &rest[i + name.len()..];
    }
    None
}

/// Finds the errors urdf-rs reports without naming the element: a joint of an
/// unknown type, and an `<inertial>` without `<mass>` or `<inertia>`. A light
/// tag scan; anything it cannot read is left to urdf-rs.
fn diagnose(text: &str) -> Result<(), UrdfError> {
    let mut link: Option<&str> = None;
    let mut in_inertial = false;
    let (mut has_mass, mut has_inertia) = (false, false);
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        rest = &rest[start + 1..];
        let Some(end) = rest.find('>') else { break };
        let tag = &rest[..end];
        rest = &rest[end + 1..];
        if tag.starts_with('!') || tag.starts_with('?') {
            continue;
        }
        let name = tag
            .trim_start_matches('/')
            .split(|c: char| c.is_whitespace() || c == '/')
            .next()
            .unwrap_or("");
        let closing = tag.starts_with('/');
        let self_closing = tag.ends_with('/');
        match (name, closing) {
            ("joint", false) => {
                if let (Some(joint), Some(kind)) = (attribute(tag, "name"), attribute(tag, "type"))
                {
                    if !JOINT_TYPES.contains(&kind) {
                        return Err(UrdfError::UnknownJointType {
                            joint: joint.to_owned(),
                            kind: kind.to_owned(),
                        });
                    }
                }
            }
            ("link", false) => link = attribute(tag, "name"),
            ("link", true) => link = None,
            ("inertial", false) => {
                in_inertial = !self_closing;
                has_mass = false;
                has_inertia = false;
                if self_closing {
                    if let Some(l) = link {
                        return Err(UrdfError::MissingInertia { link: l.to_owned() });
                    }
                }
            }
            ("inertial", true) => {
                in_inertial = false;
                if !(has_mass && has_inertia) {
                    if let Some(l) = link {
                        return Err(UrdfError::MissingInertia { link: l.to_owned() });
                    }
                }
            }
            ("mass", false) if in_inertial => has_mass = true,
            ("inertia", false) if in_inertial => has_inertia = true,
            _ => {}
        }
    }
    Ok(())
}
