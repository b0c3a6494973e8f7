//! `[kitchen]`: the selective-interaction task (the paper's Sec. IV-B): its objects in their
//! fixed order, each object's goal state and tolerance, the scripted demonstrator's motions,
//! and the difficulties (g*, g⁻ and Table III's guidance for each). Only a study whose
//! `[scene] task` is `kitchen` has this section; the scene-dependent checks (an object that
//! is no body of the scene, a goal of the wrong width) are the task's (`tasks::kitchen`).

use std::collections::BTreeMap;

use crate::settings::Problems;
use crate::settings::guidance::check_w_alpha_gamma;

/// The task's section of the study file, `[kitchen]`, for its registry entry.
pub static SECTION: crate::settings::Section<KitchenSettings> = crate::settings::Section {
    name: "kitchen",
    validate: KitchenSettings::validate,
    kind: std::marker::PhantomData,
};

/// The kitchen's settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KitchenSettings {
    /// o₁ … o_m: the objects (bodies of the scene) in the fixed order every demo follows.
    pub sequence: Vec<String>,
    /// Each object's handle geom, goal state and tolerance, by name.
    pub objects: BTreeMap<String, ObjectSettings>,
    /// n, the objects of a goal (the paper: 5 of 7).
    pub goal_size: usize,
    /// How many objects each demo completes (the paper: 4, so a goal is just outside the data).
    pub objects_per_demo: usize,
    /// `fixed`: each demo does its objects in `sequence` order (Franka Kitchen); `varied`:
    /// in an order drawn per demo (the multi-modal dataset).
    pub order: DemoOrder,
    /// The end effector's height between objects (m): above every handle and door.
    pub transit_height_m: f64,
    /// The end effector's height when it closes on a handle (m).
    pub grasp_height_m: f64,
    /// The kettle is carried this high above the counter (m, its centre's height + this).
    pub carry_height_m: f64,
    /// A handle is dragged this fraction past its goal (the joint's range stops it).
    pub drag_overshoot: f64,
    /// Duration of a drag along a handle's path, drawn per object (s).
    pub drag_s: [f64; 2],
    /// Duration of the kettle's carry to its goal (s).
    pub carry_s: [f64; 2],
    /// Gripper opening time after a drag or a put-down (s).
    pub release_s: f64,
    /// Rise from the handle to the transit height (s).
    pub rise_s: f64,
    /// The via-point of each transit is raised by a draw from this range (m).
    pub raise_m: [f64; 2],
    /// The difficulties, by name (`easy`, `medium`, `hard` in the paper).
    pub difficulties: BTreeMap<String, Difficulty>,
    /// The difficulty `legible sweep` runs on (the paper's ablation: Kitchen Medium).
    pub sweep_difficulty: String,
    /// How the gripper comes onto a handle: `down` from `transit_height_m` to `grasp_height_m`
    /// (our primitive kitchen, gripper down); `front`, along +y from `standoff_m` in front of
    /// the handle, wherever it is (Franka Kitchen, gripper pointing at the kitchen).
    #[serde(skip_serializing_if = "Approach::is_down")]
    pub approach: Approach,
    /// With `approach = "front"`: how far in front of a handle (m) each approach starts and
    /// each back-off ends.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub standoff_m: Option<f64>,
    /// The largest displacement a scripted motion asks of one control step at its peak (m);
    /// none: [`super::script::MAX_STEP_M`]. The controller moves at most 0.04 m a step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_step_m: Option<f64>,
}

/// How the demonstrator's gripper comes onto a handle ([`KitchenSettings::approach`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Approach {
    #[default]
    Down,
    Front,
}

impl Approach {
    fn is_down(&self) -> bool {
        *self == Self::Down
    }
}

/// One object of the kitchen.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectSettings {
    /// The geom the gripper closes on (a hinge's or slide's handle; the kettle's body).
    pub handle: String,
    /// Its goal state: one joint position (rad or m) or a free body's centre (3, m).
    pub goal: Vec<f64>,
    /// Done when its state is within this L2 distance of the goal (the object's units).
    pub tolerance: f64,
    /// The scene body the handle is on, whose first joint the demonstrator drags (a free
    /// body: carries); none: the body named as the object.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// The joints whose positions are the object's state, in order (D4RL's
    /// `OBS_ELEMENT_INDICES`; a free joint gives 7: position and quaternion w, x, y, z); none:
    /// the body's own state (a free body's position, or its first joint's position).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<String>,
    /// The demonstrator closes this far past the handle's centre along the approach (m;
    /// negative: short of it).
    #[serde(skip_serializing_if = "is_zero")]
    pub grasp_offset_m: f64,
    /// The demonstrator drags the handle this fraction past its goal; none:
    /// `kitchen.drag_overshoot`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overshoot: Option<f64>,
    /// The wrist angle (rad) the demonstrator holds on this object (a scene whose controller
    /// has the wrist: `mujoco_sim`'s `wrist` mode).
    #[serde(skip_serializing_if = "is_zero")]
    pub wrist: f64,
    /// With `approach = "front"`: the demonstrator pushes the handle instead of grasping it,
    /// the closed fingers following the handle's path this far behind it (in the dragged
    /// joint's units: Franka Kitchen's knobs, whose bar turns out of a fixed grip); 0: grasps.
    #[serde(skip_serializing_if = "is_zero")]
    pub push_lead: f64,
}

fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

/// Which order a demo does its objects in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DemoOrder {
    Fixed,
    Varied,
}

/// g*, g⁻ and Legibility Diffuser's guidance (Table III) of one difficulty.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Difficulty {
    pub g_star: Vec<String>,
    pub g_minus: Vec<String>,
    pub w: f64,
    pub alpha: f64,
    pub gamma: f64,
    /// Our own w, α, γ for this difficulty, sampled as a second Legibility Diffuser row
    /// (`arms::LEGIBILITY_DIFFUSER_TUNED`); none: that arm does not run on this difficulty.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tuned: Option<TunedGuidance>,
}

/// w, α, γ of the tuned Legibility Diffuser row (`tuned = { w = …, alpha = …, gamma = … }`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunedGuidance {
    pub w: f64,
    pub alpha: f64,
    pub gamma: f64,
}

impl Default for Difficulty {
    fn default() -> Self {
        Self {
            g_star: Vec::new(),
            g_minus: Vec::new(),
            w: 5.0,
            alpha: 0.9,
            gamma: 0.75,
            tuned: None,
        }
    }
}

impl Difficulty {
    /// o*: the one object of g* not in g⁻; `None` unless exactly one differs.
    pub fn o_star(&self) -> Option<&str> {
        only_one_of(&self.g_star, &self.g_minus)
    }

    /// o⁻: the one object of g⁻ not in g*.
    pub fn o_minus(&self) -> Option<&str> {
        only_one_of(&self.g_minus, &self.g_star)
    }
}

fn only_one_of<'a>(set: &'a [String], other: &[String]) -> Option<&'a str> {
    let mut differing = set.iter().filter(|name| !other.contains(name));
    match (differing.next(), differing.next()) {
        (Some(name), None) => Some(name),
        _ => None,
    }
}

impl Default for KitchenSettings {
    fn default() -> Self {
        Self {
            sequence: Vec::new(),
            objects: BTreeMap::new(),
            goal_size: 5,
            objects_per_demo: 4,
            order: DemoOrder::Fixed,
            transit_height_m: 0.25,
            grasp_height_m: 0.13,
            carry_height_m: 0.10,
            drag_overshoot: 0.1,
            drag_s: [0.9, 1.4],
            carry_s: [0.8, 1.2],
            release_s: 0.3,
            rise_s: 0.5,
            raise_m: [0.0, 0.08],
            difficulties: BTreeMap::new(),
            sweep_difficulty: "medium".into(),
            approach: Approach::Down,
            standoff_m: None,
            max_step_m: None,
        }
    }
}

impl KitchenSettings {
    /// What the demos depend on: everything but the difficulties and the sweep's choice of one
    /// (those change the goals an arm is asked for, not the dataset or the training).
    pub fn demonstrator(&self) -> Self {
        Self {
            difficulties: BTreeMap::new(),
            sweep_difficulty: String::new(),
            ..self.clone()
        }
    }

    /// What the oracle's plans, the rollouts of the paper's arms and the sweep depend on:
    /// everything but the tuned guidance, which only the tuned arm's rollouts read (through
    /// their guidance).
    pub fn without_tuned(&self) -> Self {
        let mut settings = self.clone();
        for difficulty in settings.difficulties.values_mut() {
            difficulty.tuned = None;
        }
        settings
    }

    pub fn validate(&self, problems: &mut Problems) {
        if self.sequence.is_empty() {
            problems.invalid(
                "sequence",
                "must name the scene's objects in their fixed order",
            );
        }
        for (index, name) in self.sequence.iter().enumerate() {
            if self.sequence[..index].contains(name) {
                problems.invalid("sequence", format!("names {name:?} twice"));
            } else if !self.objects.contains_key(name) {
                problems.invalid(
                    "sequence",
                    format!("{name:?} has no [kitchen.objects.{name}] table (its handle, goal, tolerance)"),
                );
            }
        }
        let mut objects = problems.section("objects");
        for (name, object) in &self.objects {
            let mut this = objects.section(name);
            if !self.sequence.contains(name) {
                this.invalid(
                    "handle",
                    format!("object {name:?} is not in kitchen.sequence"),
                );
            }
            if object.handle.is_empty() {
                this.invalid("handle", "must name the geom the gripper closes on");
            }
            if object.goal.is_empty() || object.goal.iter().any(|v| !v.is_finite()) {
                this.invalid(
                    "goal",
                    format!(
                        "must be the object's goal state (its state's numbers), got {:?}",
                        object.goal
                    ),
                );
            }
            this.positive("tolerance", object.tolerance);
            if let Some(overshoot) = object.overshoot {
                this.non_negative("overshoot", overshoot);
            }
            if !object.grasp_offset_m.is_finite() || object.grasp_offset_m.abs() > 0.1 {
                this.invalid(
                    "grasp_offset_m",
                    format!("must lie within ±0.1 m, got {}", object.grasp_offset_m),
                );
            }
            if !object.wrist.is_finite() || object.wrist.abs() > std::f64::consts::PI {
                this.invalid(
                    "wrist",
                    format!("must lie within ±π rad, got {}", object.wrist),
                );
            }
        }
        match (self.approach, self.standoff_m) {
            (Approach::Front, None) => problems.invalid(
                "standoff_m",
                "approach = \"front\" needs standoff_m, the distance in front of a handle (m)",
            ),
            (Approach::Front, Some(standoff)) => problems.positive("standoff_m", standoff),
            (Approach::Down, Some(_)) => {
                problems.invalid("standoff_m", "is read only with approach = \"front\"")
            }
            (Approach::Down, None) => {}
        }
        if let Some(step) = self.max_step_m
            && !(step.is_finite() && (1e-3..=0.04).contains(&step))
        {
            problems.invalid(
                "max_step_m",
                format!(
                    "must lie within [0.001, 0.04] m (the controller's largest step), got {step}"
                ),
            );
        }
        let m = self.sequence.len();
        if self.goal_size == 0 || self.goal_size > m {
            problems.invalid(
                "goal_size",
                format!(
                    "must lie in 1 ..= the {m} objects of kitchen.sequence, got {}",
                    self.goal_size
                ),
            );
        }
        if self.objects_per_demo == 0 || self.objects_per_demo > m {
            problems.invalid(
                "objects_per_demo",
                format!(
                    "must lie in 1 ..= the {m} objects of kitchen.sequence, got {}",
                    self.objects_per_demo
                ),
            );
        }
        for (key, value) in [
            ("transit_height_m", self.transit_height_m),
            ("grasp_height_m", self.grasp_height_m),
            ("carry_height_m", self.carry_height_m),
            ("release_s", self.release_s),
            ("rise_s", self.rise_s),
        ] {
            problems.positive(key, value);
        }
        if self.grasp_height_m >= self.transit_height_m {
            problems.invalid(
                "grasp_height_m",
                format!(
                    "must lie below transit_height_m ({}), got {}",
                    self.transit_height_m, self.grasp_height_m
                ),
            );
        }
        problems.non_negative("drag_overshoot", self.drag_overshoot);
        problems.interval("drag_s", self.drag_s, [1e-3, 60.0]);
        problems.interval("carry_s", self.carry_s, [1e-3, 60.0]);
        problems.interval("raise_m", self.raise_m, [0.0, 1.0]);
        if self.difficulties.is_empty() {
            problems.invalid(
                "difficulties",
                "must define at least one difficulty (g*, g⁻)",
            );
        }
        let mut difficulties = problems.section("difficulties");
        for (name, difficulty) in &self.difficulties {
            difficulty.validate(self, &mut difficulties.section(name));
        }
        if !self.difficulties.contains_key(&self.sweep_difficulty) {
            problems.invalid(
                "sweep_difficulty",
                format!(
                    "{:?} is not a difficulty; the difficulties are {}",
                    self.sweep_difficulty,
                    self.difficulty_names().join(", ")
                ),
            );
        }
    }

    /// The difficulties' names, in the table's (alphabetical) order.
    pub fn difficulty_names(&self) -> Vec<&str> {
        self.difficulties.keys().map(String::as_str).collect()
    }
}

impl Difficulty {
    fn validate(&self, kitchen: &KitchenSettings, problems: &mut Problems) {
        for (key, goal) in [("g_star", &self.g_star), ("g_minus", &self.g_minus)] {
            if goal.len() != kitchen.goal_size {
                problems.invalid(
                    key,
                    format!(
                        "a goal is {} objects (kitchen.goal_size), got {}: {goal:?}",
                        kitchen.goal_size,
                        goal.len()
                    ),
                );
            }
            for (index, name) in goal.iter().enumerate() {
                if !kitchen.sequence.contains(name) {
                    problems.invalid(
                        key,
                        format!(
                            "{name:?} is not an object of the kitchen; the objects are {}",
                            kitchen.sequence.join(", ")
                        ),
                    );
                } else if goal[..index].contains(name) {
                    problems.invalid(key, format!("names {name:?} twice"));
                }
            }
        }
        let mut same = self.g_star.clone();
        same.sort();
        let mut other = self.g_minus.clone();
        other.sort();
        if same == other {
            problems.invalid(
                "g_minus",
                "is the same set as g_star: o* would equal o⁻ (they must differ in one object)",
            );
        } else if self.o_star().is_none() || self.o_minus().is_none() {
            problems.invalid(
                "g_minus",
                format!(
                    "must share all but one object with g_star (o* and o⁻ are the one that \
                     differs), got g_star {:?}, g_minus {:?}",
                    self.g_star, self.g_minus
                ),
            );
        }
        check_w_alpha_gamma(problems, self.w, self.alpha, self.gamma);
        if let Some(tuned) = &self.tuned {
            check_w_alpha_gamma(
                &mut problems.section("tuned"),
                tuned.w,
                tuned.alpha,
                tuned.gamma,
            );
        }
    }
}
