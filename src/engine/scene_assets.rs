//! Scenes whose meshes and textures come from a package: the scene names the source in
//! `<custom><text name="legible:assets" data="SOURCE"/></custom>` (MuJoCo keeps it, Drake ignores
//! it), and before either engine opens the file the assets are fetched, converted and linked
//! beside it, once (`python/franka_kitchen.py`'s `ensure_assets`: the pinned wheel, checked
//! against its SHA-256, converted into the cache, linked as `franka_kitchen_assets/`). A scene
//! without the marker is left alone and no Python runs.

use std::path::Path;

use pyo3::prelude::*;

use super::interpreter::{environment, import, with_python};
use super::mjcf::MjcfError;

/// The name of the `<custom><text>` element that names a scene's asset source.
pub const MARKER: &str = "legible:assets";

/// The scene's asset source, if its text names one.
pub fn source(document: &roxmltree::Document<'_>) -> Option<String> {
    custom_text(document, MARKER)
}

/// The data of the scene's `<custom><text name="NAME" data=…/>`, if it has one.
pub fn custom_text(document: &roxmltree::Document<'_>, name: &str) -> Option<String> {
    document
        .descendants()
        .filter(|node| node.tag_name().name() == "text")
        .filter(|node| {
            node.parent_element()
                .is_some_and(|p| p.tag_name().name() == "custom")
        })
        .find(|node| node.attribute("name") == Some(name))
        .and_then(|node| node.attribute("data"))
        .map(str::to_string)
}

/// Makes the assets the scene at `path` names available beside it (see the module doc).
pub fn ensure(path: &Path, document: &roxmltree::Document<'_>) -> Result<(), MjcfError> {
    let Some(source) = source(document) else {
        return Ok(());
    };
    let failed = |message: String| MjcfError::Assets {
        path: path.to_path_buf(),
        origin: source.clone(),
        message,
    };
    let python = environment()
        .map_err(|error| failed(error.to_string()))?
        .python
        .to_string_lossy()
        .into_owned();
    let scene = path.to_string_lossy().into_owned();
    with_python("franka_kitchen.ensure_assets", |py| {
        import(py, "franka_kitchen")?
            .call_method1("ensure_assets", (scene, source.as_str(), python))?
            .extract::<String>()
    })
    .map(drop)
    .map_err(|error| failed(error.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_marker_is_read_only_inside_custom() {
        let named =
            "<mujoco><custom><text name=\"legible:assets\" data=\"pkg==1\"/></custom></mujoco>";
        let document = roxmltree::Document::parse(named).unwrap();
        assert_eq!(source(&document).as_deref(), Some("pkg==1"));
        let elsewhere =
            "<mujoco><asset><text name=\"legible:assets\" data=\"pkg==1\"/></asset></mujoco>";
        let document = roxmltree::Document::parse(elsewhere).unwrap();
        assert_eq!(source(&document), None);
        let document = roxmltree::Document::parse("<mujoco/>").unwrap();
        assert!(
            ensure(Path::new("x.xml"), &document).is_ok(),
            "no marker: nothing runs"
        );
    }
}
