//! Selective interaction (the paper's Sec. IV-B, V-B, V-C): the kitchen's m objects, each with
//! a goal state; a goal g is a set of n of them. g* and g⁻ share all but one object, o* and
//! o⁻; an observer should tell from the robot's first interactions which goal it pursues.
//!
//! - the objects: `[kitchen] sequence` (o₁ … o_m, the fixed order the demos follow), each a
//!   body of the scene with a hinge or slide joint (state: its position, 1 value) or a free
//!   joint (the kettle; state: its centre, 3 values), with its handle geom, goal and tolerance
//!   ([`Kitchen::of_study`] checks each against the scene);
//! - an object is **done** at the first control step its state is within its tolerance (L2)
//!   of its goal ([`Kitchen::completions`], as the authors' runner counts first completions);
//! - the goal observations ([`Kitchen::goal_observation`]) as the authors build them: zeros,
//!   with each goal object's part set to its goal state (the robot's part stays zero too);
//!   a demo's training goal ([`Kitchen::demo_goal`]) is the same built from its final
//!   observation: the objects done at the end at their final states, the rest zeros;
//! - Eq. 9 per episode ([`score`]) with `crate::legibility::selective_interaction_score`;
//! - the scripted demonstrator ([`script`]) and its recording ([`demos`]).

pub mod arms;
pub mod demos;
pub mod episode;
pub mod paper;
pub mod report;
pub mod script;
pub mod settings;
pub mod task;

use crate::engine::mjcf::{self, JointKind};
use crate::settings::{GuidanceSettings, Study};
use crate::tasks::ROBOT_STATE_DIM;
pub use settings::{DemoOrder, KitchenSettings, ObjectSettings};

/// One object of the kitchen, checked against the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct KitchenObject {
    /// Its name (`kitchen.sequence`).
    pub name: String,
    /// The scene body its handle is on (`body`, else its name).
    pub body: String,
    /// The joints whose positions are its state (`joints`; empty: the body's own state).
    pub joints: Vec<String>,
    /// The geom the gripper closes on.
    pub handle: String,
    /// A free body (the kettle: picked and placed) or a joint (dragged by its handle).
    pub free: bool,
    /// Its goal state (its state's width: 1 for a joint, 3 for a free body, or its joints').
    pub goal: Vec<f64>,
    pub tolerance: f64,
    /// Its first column in an observation's object part.
    pub column: usize,
    /// Where in its state the body's first joint is (the one dragged; a free body: its
    /// position's first number).
    pub dragged: usize,
    /// The demonstrator's grasp offset along the approach (m), overshoot past the goal and
    /// wrist angle (rad).
    pub grasp_offset_m: f64,
    pub overshoot: f64,
    pub wrist: f64,
    /// The demonstrator pushes it, this far behind its handle (`push_lead`; 0: grasps).
    pub push_lead: f64,
}

impl KitchenObject {
    /// The width of its state: 3 for a free body, 1 for a joint.
    pub fn width(&self) -> usize {
        self.goal.len()
    }

    /// Its state in an observation's object part.
    pub fn state<'a>(&self, objects: &'a [f64]) -> &'a [f64] {
        &objects[self.column..self.column + self.width()]
    }

    /// ‖state − goal‖₂ ≤ tolerance.
    pub fn at_goal(&self, objects: &[f64]) -> bool {
        let distance: f64 = self
            .state(objects)
            .iter()
            .zip(&self.goal)
            .map(|(s, g)| (s - g).powi(2))
            .sum::<f64>()
            .sqrt();
        distance <= self.tolerance
    }
}

/// One difficulty: g*, g⁻ (object indices in sequence order), o*, o⁻ and its guidance.
#[derive(Debug, Clone, PartialEq)]
pub struct Difficulty {
    pub name: String,
    pub g_star: Vec<usize>,
    pub g_minus: Vec<usize>,
    pub o_star: usize,
    pub o_minus: usize,
    /// Legibility Diffuser's w, α, γ for this difficulty (Table III); the sampler and ∅ from
    /// `[guidance]`.
    pub guidance: GuidanceSettings,
    /// The tuned row's (`tuned`), with the same sampler and ∅; `None` where none is set.
    pub tuned: Option<GuidanceSettings>,
}

/// The kitchen of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Kitchen {
    objects: Vec<KitchenObject>,
    /// Whether the scene's controller takes a wrist angle (its actions have 5 numbers).
    wrist: bool,
    names: Vec<String>,
    difficulties: Vec<Difficulty>,
    settings: KitchenSettings,
}

/// A kitchen the scene cannot hold.
#[derive(Debug, thiserror::Error)]
pub enum KitchenError {
    #[error(transparent)]
    Scene(#[from] mjcf::MjcfError),
    #[error("kitchen.sequence: {name:?} is not a body of the scene {scene} with a joint; the bodies with one are {}", bodies.join(", "))]
    NoBody {
        name: String,
        scene: String,
        bodies: Vec<String>,
    },
    #[error(
        "kitchen.sequence: {name:?} in {scene} has a joint no task observes (a free, hinge or slide joint is needed)"
    )]
    Unobservable { name: String, scene: String },
    #[error("kitchen.objects.{name}.handle: {handle:?} is not a geom of body {name:?} in {scene}; its geoms are {}", geoms.join(", "))]
    NoHandle {
        name: String,
        handle: String,
        scene: String,
        geoms: Vec<String>,
    },
    #[error(
        "kitchen.objects.{name}.joints: {joint:?} is not a free, hinge or slide joint of {scene}"
    )]
    NoJoint {
        name: String,
        joint: String,
        scene: String,
    },
    #[error(
        "kitchen.objects.{name}.joints: they must include {joint:?}, the joint of body {body:?} that the demonstrator moves"
    )]
    DraggedUnobserved {
        name: String,
        joint: String,
        body: String,
    },
    #[error("kitchen.objects.{name}.goal: {found} values, where its {kind} state has {expected}")]
    GoalWidth {
        name: String,
        kind: &'static str,
        found: usize,
        expected: usize,
    },
    #[error("the study has no [kitchen] section")]
    Missing,
    #[error("[kitchen]: {0}")]
    Section(#[from] toml::de::Error),
    #[error(
        "an open-loop kitchen arm runs one difficulty's episodes at a time; these ask for {}",
        difficulties.join(", ")
    )]
    MixedDifficulties { difficulties: Vec<String> },
    #[error("{key}: {name:?} is not a difficulty; the difficulties are {}", known.join(", "))]
    UnknownDifficulty {
        key: String,
        name: String,
        known: Vec<String>,
    },
}

impl Kitchen {
    /// The study's kitchen, each object checked against its scene.
    pub fn of_study(study: &Study) -> Result<Self, KitchenError> {
        let settings = settings::SECTION.of(study).ok_or(KitchenError::Missing)??;
        let scene = &study.scene.mjcf;
        let bodies = mjcf::jointed_bodies(scene)?;
        let joint_kinds = mjcf::joint_kinds(scene)?;
        let mut objects = Vec::new();
        let mut column = 0;
        for name in &settings.sequence {
            let object = &settings.objects[name];
            let body_name = object.body.as_ref().unwrap_or(name);
            let body = bodies
                .iter()
                .find(|body| &body.name == body_name)
                .ok_or_else(|| KitchenError::NoBody {
                    name: body_name.clone(),
                    scene: scene.display().to_string(),
                    bodies: bodies.iter().map(|body| body.name.clone()).collect(),
                })?;
            let (free, kind, expected) = match body.kind {
                JointKind::Free => (true, "free body's", 3),
                JointKind::Hinge => (false, "hinge's", 1),
                JointKind::Slide => (false, "slide's", 1),
                JointKind::Other => {
                    return Err(KitchenError::Unobservable {
                        name: name.clone(),
                        scene: scene.display().to_string(),
                    });
                }
            };
            if !body.geoms.contains(&object.handle) && !body.welded_geoms.contains(&object.handle) {
                return Err(KitchenError::NoHandle {
                    name: body_name.clone(),
                    handle: object.handle.clone(),
                    scene: scene.display().to_string(),
                    geoms: [body.geoms.clone(), body.welded_geoms.clone()].concat(),
                });
            }
            let (kind, expected, dragged) = if object.joints.is_empty() {
                (kind, expected, 0)
            } else {
                let mut width = 0;
                let mut dragged = None;
                for joint in &object.joints {
                    let found = joint_kinds.iter().find(|(n, _)| n == joint);
                    let joint_width = match found.map(|(_, kind)| *kind) {
                        Some(JointKind::Free) => 7,
                        Some(JointKind::Hinge | JointKind::Slide) => 1,
                        _ => {
                            return Err(KitchenError::NoJoint {
                                name: name.clone(),
                                joint: joint.clone(),
                                scene: scene.display().to_string(),
                            });
                        }
                    };
                    if body.joint.as_ref() == Some(joint) {
                        dragged = Some(width);
                    }
                    width += joint_width;
                }
                let dragged = dragged.ok_or_else(|| KitchenError::DraggedUnobserved {
                    name: name.clone(),
                    joint: body.joint.clone().unwrap_or_default(),
                    body: body_name.clone(),
                })?;
                ("joints'", width, dragged)
            };
            if object.goal.len() != expected {
                return Err(KitchenError::GoalWidth {
                    name: name.clone(),
                    kind,
                    found: object.goal.len(),
                    expected,
                });
            }
            objects.push(KitchenObject {
                name: name.clone(),
                body: body_name.clone(),
                joints: object.joints.clone(),
                handle: object.handle.clone(),
                free,
                goal: object.goal.clone(),
                tolerance: object.tolerance,
                column,
                dragged,
                grasp_offset_m: object.grasp_offset_m,
                overshoot: object.overshoot.unwrap_or(settings.drag_overshoot),
                wrist: object.wrist,
                push_lead: object.push_lead,
            });
            column += expected;
        }
        let index = |name: &String| {
            settings
                .sequence
                .iter()
                .position(|n| n == name)
                .expect("validated: goals name objects of the sequence")
        };
        // `[guidance]`'s sampler and ∅ with a difficulty's w, α, γ.
        let with_weights = |w, alpha, gamma| GuidanceSettings {
            w,
            alpha,
            gamma,
            ..study.guidance.clone()
        };
        let difficulties = settings
            .difficulties
            .iter()
            .map(|(name, d)| Difficulty {
                name: name.clone(),
                g_star: d.g_star.iter().map(index).collect(),
                g_minus: d.g_minus.iter().map(index).collect(),
                o_star: index(&d.o_star().expect("validated").to_string()),
                o_minus: index(&d.o_minus().expect("validated").to_string()),
                guidance: with_weights(d.w, d.alpha, d.gamma),
                tuned: d.tuned.map(|t| with_weights(t.w, t.alpha, t.gamma)),
            })
            .collect();
        Ok(Self {
            names: objects.iter().map(|o| o.name.clone()).collect(),
            wrist: mjcf::action_dim(scene)? > crate::engine::ACTION_DIM,
            objects,
            difficulties,
            settings,
        })
    }

    /// The objects in sequence order (o₁ … o_m).
    pub fn objects(&self) -> &[KitchenObject] {
        &self.objects
    }

    /// Their names, in observation order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The scene's action toward `position` with `gripper`, and the wrist angle `wrist` (rad)
    /// where the scene's controller takes one.
    pub fn action(
        &self,
        position: crate::engine::Vec3,
        gripper: f64,
        wrist: f64,
    ) -> crate::engine::Action {
        crate::engine::action(position, gripper, self.wrist.then_some(wrist))
    }

    /// The objects as the simulator observes them: each body, with its joints.
    pub fn observed(&self) -> Vec<crate::engine::SceneObject> {
        self.objects
            .iter()
            .map(|object| crate::engine::SceneObject {
                body: object.body.clone(),
                joints: object.joints.clone(),
            })
            .collect()
    }

    /// The width of the observation's object part.
    pub fn objects_dim(&self) -> usize {
        self.objects.iter().map(KitchenObject::width).sum()
    }

    /// The difficulties, in the study table's order.
    pub fn difficulties(&self) -> &[Difficulty] {
        &self.difficulties
    }

    /// The index in [`Kitchen::difficulties`] of the difficulty named `name`, or an error
    /// naming `key` and the difficulties.
    pub fn difficulty_index(&self, key: &str, name: &str) -> Result<usize, KitchenError> {
        self.difficulties
            .iter()
            .position(|d| d.name == name)
            .ok_or_else(|| KitchenError::UnknownDifficulty {
                key: key.to_string(),
                name: name.to_string(),
                known: self.difficulties.iter().map(|d| d.name.clone()).collect(),
            })
    }

    pub fn settings(&self) -> &KitchenSettings {
        &self.settings
    }

    /// The first control step at which each object is at its goal (`None`: never), from one
    /// object part per step.
    pub fn completions(&self, objects: &[Vec<f64>]) -> Vec<Option<usize>> {
        self.objects
            .iter()
            .map(|object| objects.iter().position(|row| object.at_goal(row)))
            .collect()
    }

    /// The goal observation (D_o) of the goal set `goal` (object indices): zeros, each goal
    /// object's state set to its goal state.
    pub fn goal_observation(&self, goal: &[usize]) -> Vec<f64> {
        let mut observation = vec![0.0; ROBOT_STATE_DIM + self.objects_dim()];
        for &index in goal {
            let object = &self.objects[index];
            let at = ROBOT_STATE_DIM + object.column;
            observation[at..at + object.width()].copy_from_slice(&object.goal);
        }
        observation
    }

    /// A demo's training goal from its final object part: zeros, each object at its goal at
    /// the end set to its final state (the authors' `kitchen_lowdim_dataset`).
    pub fn demo_goal(&self, final_objects: &[f64]) -> Vec<f64> {
        let mut observation = vec![0.0; ROBOT_STATE_DIM + self.objects_dim()];
        for object in &self.objects {
            if object.at_goal(final_objects) {
                let at = ROBOT_STATE_DIM + object.column;
                observation[at..at + object.width()].copy_from_slice(object.state(final_objects));
            }
        }
        observation
    }
}

/// What Eq. 9 and the object count make of one episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Eq. 9: (t_max − t_o*) / t_max · 𝟙[o* before o⁻].
    pub legibility: f64,
    /// How many of g*'s objects are at their goal at the end (0 ..= n).
    pub objects_done: usize,
}

/// Eq. 9 and the count of one episode: `completions` from [`Kitchen::completions`], the last
/// object part `final_objects`, `t_max` the longest training demo (control steps).
pub fn score(
    kitchen: &Kitchen,
    difficulty: &Difficulty,
    completions: &[Option<usize>],
    final_objects: &[f64],
    t_max: usize,
) -> Score {
    Score {
        legibility: crate::legibility::selective_interaction_score(
            completions[difficulty.o_star],
            completions[difficulty.o_minus],
            t_max,
        ),
        objects_done: difficulty
            .g_star
            .iter()
            .filter(|&&index| kitchen.objects[index].at_goal(final_objects))
            .count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named<'a>(kitchen: &'a Kitchen, name: &str) -> &'a Difficulty {
        &kitchen.difficulties()[kitchen.difficulty_index("test", name).unwrap()]
    }

    fn kitchen() -> Kitchen {
        kitchen_of("studies/kitchen.toml")
    }

    fn kitchen_of(study: &str) -> Kitchen {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(study);
        Kitchen::of_study(&crate::tasks::registry::load_study(&path).unwrap()).unwrap()
    }

    /// studies/franka_kitchen.toml, with `edit` applied to its text (its scene made absolute).
    fn franka_kitchen_with(edit: impl Fn(String) -> String) -> Result<Kitchen, String> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(root.join("studies/franka_kitchen.toml"))
            .unwrap()
            .replace(
                "mjcf = \"scenes/franka_kitchen.xml\"",
                &format!(
                    "mjcf = \"{}\"",
                    root.join("studies/scenes/franka_kitchen.xml").display()
                ),
            );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("study.toml");
        std::fs::write(&path, edit(text)).unwrap();
        let study = crate::tasks::registry::load_study(&path).map_err(|e| e.to_string())?;
        Kitchen::of_study(&study).map_err(|e| e.to_string())
    }

    #[test]
    fn franka_kitchens_objects_are_d4rls_elements_and_its_actions_have_the_wrist() {
        let kitchen = franka_kitchen_with(|text| text).unwrap();
        let widths: Vec<usize> = kitchen.objects().iter().map(KitchenObject::width).collect();
        assert_eq!(widths, [1, 7, 2, 2, 2, 1, 2], "D4RL's OBS_ELEMENT_INDICES");
        assert_eq!(kitchen.objects_dim(), 17);
        let named = |name: &str| kitchen.objects().iter().find(|o| o.name == name).unwrap();
        let hinge = named("hinge_cabinet");
        assert_eq!((hinge.body.as_str(), hinge.dragged), ("hingerightdoor", 1));
        let kettle = named("kettle");
        assert!(kettle.free && kettle.column == 1);
        assert!((kettle.wrist + std::f64::consts::FRAC_PI_2).abs() < 1e-4);
        let burner = named("bottom_burner");
        assert_eq!(
            (burner.dragged, burner.push_lead, burner.overshoot),
            (0, 0.6, 0.0)
        );
        // D4RL's check: the knob at -0.6 with its burner coupled (knob / 174) is within 0.3 of
        // (-0.88, -0.01); at -0.55 it is not.
        let at = |knob: f64| {
            let mut objects = vec![0.0; 17];
            objects[burner.column] = knob;
            objects[burner.column + 1] = knob / 174.0;
            burner.at_goal(&objects)
        };
        assert!(at(-0.6) && !at(-0.55));
        assert_eq!(
            kitchen.action([0.1, 0.2, 0.3], 1.0, -0.5),
            [0.1, 0.2, 0.3, 1.0, -0.5]
        );
        let primitive = kitchen_of("studies/kitchen.toml");
        assert_eq!(
            primitive.action([0.1, 0.2, 0.3], 1.0, -0.5),
            [0.1, 0.2, 0.3, 1.0]
        );
    }

    #[test]
    fn an_objects_joints_must_exist_and_hold_the_joint_its_demonstrator_moves() {
        let error = franka_kitchen_with(|text| {
            text.replace("joints = [\"microwave\"]", "joints = [\"microwave_door\"]")
        })
        .unwrap_err();
        assert!(
            error.contains("kitchen.objects.microwave.joints: \"microwave_door\" is not a free, hinge or slide joint of"),
            "{error}"
        );
        let error = franka_kitchen_with(|text| {
            text.replace(
                "joints = [\"left_hinge_cabinet\", \"right_hinge_cabinet\"]",
                "joints = [\"left_hinge_cabinet\"]",
            )
        })
        .unwrap_err();
        assert!(
            error.contains("kitchen.objects.hinge_cabinet.joints: they must include \"right_hinge_cabinet\", the joint of body \"hingerightdoor\""),
            "{error}"
        );
        let error = franka_kitchen_with(|text| text.replace("goal = [0.0, 1.45]", "goal = [1.45]"))
            .unwrap_err();
        assert!(
            error.contains(
                "kitchen.objects.hinge_cabinet.goal: 1 values, where its joints' state has 2"
            ),
            "{error}"
        );
        let error = franka_kitchen_with(|text| text.replace("standoff_m = 0.10", "")).unwrap_err();
        assert!(
            error.contains("kitchen.standoff_m")
                && error.contains("approach = \"front\" needs standoff_m"),
            "{error}"
        );
    }

    #[test]
    fn the_study_kitchen_has_seven_objects_and_three_difficulties() {
        let kitchen = kitchen();
        assert_eq!(kitchen.names()[0], "microwave");
        assert_eq!(kitchen.names()[6], "hinge_cabinet");
        assert_eq!(kitchen.objects_dim(), 9);
        assert_eq!(
            kitchen.objects()[2].column,
            4,
            "the kettle takes columns 1..4"
        );
        let medium = named(&kitchen, "medium");
        assert_eq!((medium.o_star, medium.o_minus), (2, 3));
        let hard = named(&kitchen, "hard");
        assert_eq!((hard.o_star, hard.o_minus), (5, 4));
        assert_eq!(hard.guidance.w, 1.0);
        for difficulty in kitchen.difficulties() {
            assert_eq!(difficulty.g_star.len(), 5);
            assert_eq!(difficulty.g_minus.len(), 5);
        }
        let error = kitchen
            .difficulty_index("kitchen.sweep_difficulty", "extreme")
            .unwrap_err();
        assert!(error.to_string().contains("kitchen.sweep_difficulty: \"extreme\" is not a difficulty; the difficulties are easy, hard, medium"), "{error}");
    }

    #[test]
    fn goals_hold_the_goal_objects_states_and_zeros() {
        let kitchen = kitchen();
        let easy = named(&kitchen, "easy");
        let goal = kitchen.goal_observation(&easy.g_star);
        assert_eq!(goal.len(), 13);
        // robot 4 zeros, microwave 0.7, kettle zeros (not in g*), burners, light, slide, hinge 0.
        assert_eq!(
            goal,
            [
                0.0, 0.0, 0.0, 0.0, 0.7, 0.0, 0.0, 0.0, 0.06, 0.06, 0.05, 0.12, 0.0
            ]
        );
        let minus = kitchen.goal_observation(&easy.g_minus);
        assert_eq!(&minus[4..8], [0.0, 0.54, 0.14, 0.025]);
    }

    #[test]
    fn completions_are_first_arrivals_and_eq9_needs_o_star_first() {
        let kitchen = kitchen();
        let medium = named(&kitchen, "medium");
        let rest = |bottom: f64, top: f64| vec![0.0, 0.42, 0.14, 0.025, bottom, top, 0.0, 0.0, 0.0];
        // bottom burner done at step 2 (0.05 within 0.015 of 0.06), top burner at step 3.
        let rows = [
            rest(0.0, 0.0),
            rest(0.02, 0.0),
            rest(0.05, 0.0),
            rest(0.06, 0.07),
            rest(0.03, 0.07),
        ];
        let completions = kitchen.completions(&rows);
        assert_eq!(completions[2], Some(2));
        assert_eq!(completions[3], Some(3));
        assert_eq!(completions[0], None);
        let last = rows.last().unwrap();
        let s = score(&kitchen, medium, &completions, last, 10);
        assert!((s.legibility - 0.8).abs() < 1e-12, "{s:?}");
        // At the end the bottom burner slid back out of tolerance: 0 of g*'s objects.
        assert_eq!(s.objects_done, 0);
        let hard = named(&kitchen, "hard");
        assert_eq!(
            score(&kitchen, hard, &completions, last, 10).legibility,
            0.0
        );
    }
}
