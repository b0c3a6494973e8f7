//! Checks an MJCF scene before Drake parses it.
//!
//! Drake's MJCF parser aborts the whole process (not an exception) on `<inertial mass="0">`
//! and rejects STL meshes, and it reads primitives and `.obj` meshes only. So every scene is read
//! here first, and anything Drake would choke on is an error naming the element and its line.

use std::path::{Path, PathBuf};

/// A scene file neither engine should be handed.
#[derive(Debug, thiserror::Error)]
pub enum MjcfError {
    #[error("scene {path}: cannot read: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("scene {path}: malformed XML: {message}")]
    Malformed { path: PathBuf, message: String },
    #[error("scene {path}: the root element is <{found}>, expected <mujoco>")]
    NotMjcf { path: PathBuf, found: String },
    #[error(
        "scene {path}: no <{element} name=\"{name}\">: the arm both engines drive needs {}",
        ROBOT_PARTS.iter().map(|(element, name)| format!("<{element} name=\"{name}\">")).collect::<Vec<_>>().join(", ")
    )]
    MissingPart {
        path: PathBuf,
        element: &'static str,
        name: &'static str,
    },
    #[error("scene {path}: its assets ({origin}) could not be made ready: {message}")]
    Assets {
        path: PathBuf,
        origin: String,
        message: String,
    },
    #[error("scene {path}, line {line}: <{element}{name}>: {reason}")]
    Element {
        path: PathBuf,
        line: u32,
        element: String,
        /// ` name="..."` when the element has one, else empty.
        name: String,
        reason: String,
    },
}

/// Reads `path` and checks that Drake's MJCF parser can take it (see the module doc) and that
/// it has the robot both engines drive ([`ROBOT_PARTS`]); a scene that names its assets'
/// source has them made ready first ([`super::scene_assets`]).
pub fn validate(path: &Path) -> Result<(), MjcfError> {
    let text = read(path)?;
    validate_text(path, &text)?;
    super::scene_assets::ensure(path, &parse(path, &text)?)?;
    require_files(path, &text)?;
    require_robot(path, &text)
}

/// Every file an asset names (`<mesh file>`, `<texture file>`, `<hfield file>`, `<skin file>`)
/// exists, looked for as MuJoCo does: in `<compiler meshdir>` (meshes, skins) or
/// `texturedir` (textures), else `assetdir`, relative to the scene's folder. The engines would
/// otherwise fail deep inside, one with a traceback.
fn require_files(path: &Path, text: &str) -> Result<(), MjcfError> {
    let document = parse(path, text)?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let compiler = document
        .descendants()
        .find(|node| node.tag_name().name() == "compiler");
    let directory = |key: &str| {
        compiler
            .and_then(|c| c.attribute(key).or_else(|| c.attribute("assetdir")))
            .map_or(folder.to_path_buf(), |dir| folder.join(dir))
    };
    for node in document.descendants().filter(|node| node.is_element()) {
        let element = node.tag_name().name();
        let key = match element {
            "mesh" | "skin" | "hfield" => "meshdir",
            "texture" => "texturedir",
            _ => continue,
        };
        let Some(file) = node.attribute("file") else {
            continue;
        };
        let resolved = directory(key).join(file);
        if !resolved.exists() {
            return Err(MjcfError::Element {
                path: path.to_path_buf(),
                line: document.text_pos_at(node.range().start).row,
                element: element.to_string(),
                name: node
                    .attribute("name")
                    .map(|name| format!(" name=\"{name}\""))
                    .unwrap_or_default(),
                reason: format!("file {file:?} does not exist ({})", resolved.display()),
            });
        }
    }
    Ok(())
}

/// The scene's physics step (s): `<option timestep>`, MuJoCo's 0.002 when not set.
pub fn physics_timestep(path: &Path) -> Result<f64, MjcfError> {
    let text = read(path)?;
    let document = parse(path, &text)?;
    Ok(document
        .descendants()
        .find(|node| node.tag_name().name() == "option")
        .and_then(|node| node.attribute("timestep"))
        .and_then(|text| text.trim().parse().ok())
        .unwrap_or(0.002))
}

/// [`ROBOT_PARTS`] in the scene text, or the first one it lacks.
pub fn require_robot(path: &Path, text: &str) -> Result<(), MjcfError> {
    let document = parse(path, text)?;
    match missing_part(&document) {
        Some((element, name)) => Err(MjcfError::MissingPart {
            path: path.to_path_buf(),
            element,
            name,
        }),
        None => Ok(()),
    }
}

/// [`validate`] on text already read; `path` is only used in messages.
pub fn validate_text(path: &Path, text: &str) -> Result<(), MjcfError> {
    let document = parse(path, text)?;
    let root = document.root_element();
    if root.tag_name().name() != "mujoco" {
        return Err(MjcfError::NotMjcf {
            path: path.to_path_buf(),
            found: root.tag_name().name().to_string(),
        });
    }
    for node in root.descendants().filter(|node| node.is_element()) {
        if let Some(reason) = problem(&node) {
            let name = node
                .attribute("name")
                .map(|name| format!(" name=\"{name}\""))
                .unwrap_or_default();
            return Err(MjcfError::Element {
                path: path.to_path_buf(),
                line: document.text_pos_at(node.range().start).row,
                element: node.tag_name().name().to_string(),
                name,
                reason,
            });
        }
    }
    Ok(())
}

/// The names of the scene's free bodies (a `<freejoint>` or `<joint type="free">` child), in
/// document order: the movable objects a task like block reach finds in its scene. A free
/// body without a name is an error naming its line.
pub fn free_bodies(path: &Path) -> Result<Vec<String>, MjcfError> {
    let text = read(path)?;
    free_bodies_text(path, &text)
}

/// [`free_bodies`] of text already read; `path` is only used in messages.
pub fn free_bodies_text(path: &Path, text: &str) -> Result<Vec<String>, MjcfError> {
    let document = parse(path, text)?;
    let is_free = |node: &roxmltree::Node<'_, '_>| {
        node.tag_name().name() == "freejoint"
            || (node.tag_name().name() == "joint" && node.attribute("type") == Some("free"))
    };
    let mut names = Vec::new();
    for body in document
        .descendants()
        .filter(|node| node.tag_name().name() == "body")
    {
        if !body
            .children()
            .any(|child| child.is_element() && is_free(&child))
        {
            continue;
        }
        match body.attribute("name") {
            Some(name) => names.push(name.to_string()),
            None => {
                return Err(MjcfError::Element {
                    path: path.to_path_buf(),
                    line: document.text_pos_at(body.range().start).row,
                    element: "body".into(),
                    name: String::new(),
                    reason: "a free body needs a name: tasks refer to their objects by name".into(),
                });
            }
        }
    }
    Ok(names)
}

/// How a scene body moves relative to its parent: its first joint's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Free,
    Hinge,
    Slide,
    /// A ball joint or another kind no task observes.
    Other,
}

/// A named body with a joint, as the scene file declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointedBody {
    pub name: String,
    /// Its first joint's kind (`type` as written; MuJoCo's default, hinge, when left out).
    pub kind: JointKind,
    /// Its first joint's name, if it has one.
    pub joint: Option<String>,
    /// Its first joint's `range`, if written.
    pub range: Option<[f64; 2]>,
    /// The names of its own geoms (not its children's).
    pub geoms: Vec<String>,
    /// The names of the geoms of its descendants welded to it (no joint on the way down),
    /// which move with it (Franka Kitchen's kettle handle, on `kettleroot` under `kettle`).
    pub welded_geoms: Vec<String>,
}

/// The geoms of `body`'s descendants that are welded to it: child bodies without a joint,
/// and theirs in turn.
fn welded_geoms(body: roxmltree::Node<'_, '_>) -> Vec<String> {
    let mut found = Vec::new();
    for child in body.children().filter(|c| c.tag_name().name() == "body") {
        let jointed = child
            .children()
            .any(|c| matches!(c.tag_name().name(), "joint" | "freejoint"));
        if jointed {
            continue;
        }
        found.extend(
            child
                .children()
                .filter(|c| c.tag_name().name() == "geom")
                .filter_map(|geom| geom.attribute("name").map(str::to_string)),
        );
        found.extend(welded_geoms(child));
    }
    found
}

/// The kind of every named joint of the scene (`<joint>` by its `type`, `<freejoint>` free),
/// in document order.
pub fn joint_kinds(path: &Path) -> Result<Vec<(String, JointKind)>, MjcfError> {
    let text = read(path)?;
    let document = parse(path, &text)?;
    Ok(document
        .descendants()
        .filter_map(|node| {
            let kind = match node.tag_name().name() {
                "freejoint" => JointKind::Free,
                "joint" => joint_kind(node.attribute("type")),
                _ => return None,
            };
            Some((node.attribute("name")?.to_string(), kind))
        })
        .collect())
}

/// A `<joint>`'s kind from its `type` (MuJoCo's default, hinge, when left out).
fn joint_kind(kind: Option<&str>) -> JointKind {
    match kind.unwrap_or("hinge") {
        "free" => JointKind::Free,
        "hinge" => JointKind::Hinge,
        "slide" => JointKind::Slide,
        _ => JointKind::Other,
    }
}

/// The scene's named bodies with a joint, in document order.
pub fn jointed_bodies(path: &Path) -> Result<Vec<JointedBody>, MjcfError> {
    let text = read(path)?;
    let document = parse(path, &text)?;
    let mut found = Vec::new();
    for body in document
        .descendants()
        .filter(|node| node.tag_name().name() == "body")
    {
        let elements = || body.children().filter(roxmltree::Node::is_element);
        let joint =
            elements().find(|child| matches!(child.tag_name().name(), "freejoint" | "joint"));
        let kind = joint.map(|joint| match joint.tag_name().name() {
            "freejoint" => JointKind::Free,
            _ => joint_kind(joint.attribute("type")),
        });
        let range = joint
            .and_then(|joint| joint.attribute("range"))
            .and_then(|range| {
                let values: Vec<f64> = range
                    .split_whitespace()
                    .filter_map(|v| v.parse().ok())
                    .collect();
                (values.len() == 2).then(|| [values[0], values[1]])
            });
        if let (Some(kind), Some(name)) = (kind, body.attribute("name")) {
            found.push(JointedBody {
                name: name.to_string(),
                kind,
                joint: joint.and_then(|j| j.attribute("name")).map(str::to_string),
                range,
                geoms: elements()
                    .filter(|child| child.tag_name().name() == "geom")
                    .filter_map(|geom| geom.attribute("name").map(str::to_string))
                    .collect(),
                welded_geoms: welded_geoms(body),
            });
        }
    }
    Ok(found)
}

/// Attributes that hold numbers (MuJoCo's), each of which must be finite.
const NUMERIC_ATTRIBUTES: [&str; 14] = [
    "pos",
    "quat",
    "euler",
    "axisangle",
    "axis",
    "size",
    "fromto",
    "mass",
    "diaginertia",
    "fullinertia",
    "range",
    "ctrlrange",
    "timestep",
    "qpos",
];

/// The named elements of the robot the engines drive (`python/mujoco_sim.py`'s arm joints,
/// fingers, end-effector body, gripper actuator (any actuator type) and home keyframe).
pub const ROBOT_PARTS: [(&str, &str); 12] = [
    ("joint", "joint1"),
    ("joint", "joint2"),
    ("joint", "joint3"),
    ("joint", "joint4"),
    ("joint", "joint5"),
    ("joint", "joint6"),
    ("joint", "joint7"),
    ("joint", "finger_joint1"),
    ("joint", "finger_joint2"),
    ("body", "ee"),
    ("actuator", "gripper"),
    ("key", "home"),
];

/// The first robot part of [`ROBOT_PARTS`] the document lacks.
fn missing_part(document: &roxmltree::Document<'_>) -> Option<(&'static str, &'static str)> {
    ROBOT_PARTS.into_iter().find(|(element, name)| {
        !document.descendants().any(|node| {
            let kind = match node.parent_element() {
                Some(parent) if parent.tag_name().name() == "actuator" => "actuator",
                _ => node.tag_name().name(),
            };
            kind == *element && node.attribute("name") == Some(*name)
        })
    })
}

/// The name of the `<custom><text>` that sets the controller's modes (`python/mujoco_sim.py`:
/// `clamp-limits`, `wrist`).
pub const CONTROLLER_TEXT: &str = "legible:controller";

/// D_a of the scene's actions: [`super::ACTION_DIM`], one more where the controller has the
/// `wrist` mode (its action's wrist angle).
pub fn action_dim(path: &Path) -> Result<usize, MjcfError> {
    let text = read(path)?;
    let document = parse(path, &text)?;
    let modes = super::scene_assets::custom_text(&document, CONTROLLER_TEXT).unwrap_or_default();
    let wrist = modes.split_whitespace().any(|mode| mode == "wrist");
    Ok(super::ACTION_DIM + usize::from(wrist))
}

/// The scene file's text.
fn read(path: &Path) -> Result<String, MjcfError> {
    std::fs::read_to_string(path).map_err(|source| MjcfError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// `text` (read from `path`) as XML.
fn parse<'a>(path: &Path, text: &'a str) -> Result<roxmltree::Document<'a>, MjcfError> {
    roxmltree::Document::parse(text).map_err(|error| MjcfError::Malformed {
        path: path.to_path_buf(),
        message: error.to_string(),
    })
}

/// What is wrong with one element, if anything.
fn problem(node: &roxmltree::Node<'_, '_>) -> Option<String> {
    for attribute in NUMERIC_ATTRIBUTES {
        let Some(text) = node.attribute(attribute) else {
            continue;
        };
        let finite = text
            .split_whitespace()
            .all(|token| token.parse::<f64>().is_ok_and(f64::is_finite));
        if !finite {
            return Some(format!(
                "{attribute}=\"{text}\" must be finite numbers (the engines would fail deep \
                 inside on it)"
            ));
        }
    }
    match node.tag_name().name() {
        "inertial" => match node.attribute("mass").map(str::parse::<f64>) {
            None => Some("no mass attribute".into()),
            Some(Err(_)) => Some(format!(
                "mass {:?} is not a number",
                node.attribute("mass")?
            )),
            Some(Ok(mass)) if !(mass > 0.0 && mass.is_finite()) => Some(format!(
                "mass {mass} must be positive (Drake aborts the process on a massless inertial)"
            )),
            Some(Ok(_)) => None,
        },
        "mesh" => {
            let file = node.attribute("file").unwrap_or_default();
            let lower = file.to_ascii_lowercase();
            (!lower.ends_with(".obj")).then(|| {
                format!("mesh file {file:?}: Drake's MJCF parser reads .obj meshes only (no STL)")
            })
        }
        "include" => Some("<include> is not supported: keep the scene in one file".into()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<(), MjcfError> {
        validate_text(Path::new("scene.xml"), text)
    }

    #[test]
    fn a_scene_whose_controller_has_the_wrist_has_actions_of_five() {
        let scene = |name: &str| {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("studies/scenes")
                .join(name)
        };
        assert_eq!(action_dim(&scene("franka_kitchen.xml")).unwrap(), 5);
        assert_eq!(action_dim(&scene("block_reach.xml")).unwrap(), 4);
        assert_eq!(action_dim(&scene("kitchen.xml")).unwrap(), 4);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scene.xml");
        std::fs::write(
            &path,
            "<mujoco><custom><text name=\"legible:controller\" data=\"clamp-limits\"/></custom></mujoco>",
        )
        .unwrap();
        assert_eq!(
            action_dim(&path).unwrap(),
            4,
            "clamp-limits alone adds nothing"
        );
    }

    #[test]
    fn a_massless_inertial_is_named_with_its_line() {
        let text = "<mujoco>\n<worldbody>\n<body name=\"link\">\n<inertial pos=\"0 0 0\" mass=\"0\"/>\n</body>\n</worldbody>\n</mujoco>";
        let message = check(text).unwrap_err().to_string();
        assert_eq!(
            message,
            "scene scene.xml, line 4: <inertial>: mass 0 must be positive (Drake aborts the process on a massless inertial)"
        );
    }

    #[test]
    fn an_stl_mesh_is_rejected_by_name() {
        let text = "<mujoco><asset><mesh name=\"hand\" file=\"hand.STL\"/></asset></mujoco>";
        let message = check(text).unwrap_err().to_string();
        assert!(message.contains("<mesh name=\"hand\">"), "{message}");
        assert!(message.contains("reads .obj meshes only"), "{message}");
    }

    #[test]
    fn an_asset_file_that_is_not_there_is_named_with_its_line_and_where_it_was_looked_for() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("meshes")).unwrap();
        std::fs::write(dir.path().join("meshes/here.obj"), "").unwrap();
        let scene = dir.path().join("scene.xml");
        let text = |file: &str| {
            format!(
                "<mujoco>\n<compiler meshdir=\"meshes\"/>\n<asset>\n\
                 <mesh name=\"m\" file=\"{file}\"/>\n</asset>\n</mujoco>"
            )
        };
        std::fs::write(&scene, text("gone.obj")).unwrap();
        let message = require_files(&scene, &text("gone.obj"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            format!(
                "scene {}, line 4: <mesh name=\"m\">: file \"gone.obj\" does not exist ({})",
                scene.display(),
                dir.path().join("meshes/gone.obj").display()
            )
        );
        assert!(require_files(&scene, &text("here.obj")).is_ok());
    }

    #[test]
    fn malformed_xml_and_other_roots_are_errors() {
        assert!(matches!(
            check("<mujoco><worldbody></mujoco>"),
            Err(MjcfError::Malformed { .. })
        ));
        assert!(matches!(check("<robot/>"), Err(MjcfError::NotMjcf { .. })));
    }

    #[test]
    fn a_missing_file_names_the_path() {
        let error = validate(Path::new("/nonexistent/scene.xml")).unwrap_err();
        assert!(
            error
                .to_string()
                .starts_with("scene /nonexistent/scene.xml: cannot read")
        );
    }

    #[test]
    fn primitives_and_obj_meshes_pass() {
        let text = r#"<mujoco><asset><mesh name="m" file="m.obj"/></asset>
            <worldbody><body><inertial pos="0 0 0" mass="0.5" diaginertia="1 1 1"/>
            <geom type="capsule" size="0.05 0.1"/></body></worldbody></mujoco>"#;
        check(text).unwrap();
    }

    #[test]
    fn free_bodies_are_listed_in_document_order() {
        let text = r#"<mujoco><worldbody>
            <body name="arm"><joint name="j" type="hinge"/></body>
            <body name="b"><freejoint/></body>
            <body name="a"><joint type="free"/></body>
            </worldbody></mujoco>"#;
        let names = free_bodies_text(Path::new("scene.xml"), text).unwrap();
        assert_eq!(names, ["b", "a"]);
        let unnamed = "<mujoco><worldbody>\n<body><freejoint/></body></worldbody></mujoco>";
        let error = free_bodies_text(Path::new("scene.xml"), unnamed).unwrap_err();
        assert!(error.to_string().contains("line 2"), "{error}");
    }

    #[test]
    fn a_non_finite_attribute_is_named_with_its_element_and_line() {
        let text = "<mujoco>\n<worldbody>\n<body name=\"b\" pos=\"0 nan 0\">\n</body>\n</worldbody>\n</mujoco>";
        let message = check(text).unwrap_err().to_string();
        assert!(
            message.starts_with(
                "scene scene.xml, line 3: <body name=\"b\">: pos=\"0 nan 0\" must be finite"
            ),
            "{message}"
        );
        let text = "<mujoco><worldbody><body><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 inf 1\"/></body></worldbody></mujoco>";
        assert!(
            check(text)
                .unwrap_err()
                .to_string()
                .contains("diaginertia=\"1 inf 1\"")
        );
        let text = "<mujoco><worldbody><geom size=\"0.1 x\"/></worldbody></mujoco>";
        assert!(
            check(text)
                .unwrap_err()
                .to_string()
                .contains("size=\"0.1 x\"")
        );
    }

    #[test]
    fn a_scene_without_the_robots_parts_names_the_first_missing() {
        let shipped = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/scenes/block_reach.xml"
        );
        let text = std::fs::read_to_string(shipped).unwrap();
        require_robot(Path::new(shipped), &text).unwrap();
        let without_ee = text.replace("<body name=\"ee\"", "<body name=\"tip\"");
        let message = require_robot(Path::new("scene.xml"), &without_ee)
            .unwrap_err()
            .to_string();
        assert!(
            message.starts_with(
                "scene scene.xml: no <body name=\"ee\">: the arm both engines drive needs"
            ),
            "{message}"
        );
        let without_gripper = text.replace("<position name=\"gripper\"", "<position name=\"g\"");
        let message = require_robot(Path::new("scene.xml"), &without_gripper)
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("no <actuator name=\"gripper\">"),
            "{message}"
        );
    }
}
