//! A task's own section of the study file (`[kitchen]`): the settings layer keeps it as the
//! task parsed it (`Study::sections`) and asks the task's [`TaskSection`] to parse and
//! validate it, so that its errors are located like every other key's.

use std::marker::PhantomData;

use serde::de::{DeserializeOwned, DeserializeSeed, IgnoredAny, MapAccess, Visitor};

use super::Problems;

/// The tasks a study may name, as the settings see them (`crate::tasks::registry` is one):
/// passed in, so that this layer knows no task.
pub trait TaskCatalog {
    /// The task `name`'s own section (`Some(None)`: it has none); `None`: no such task.
    fn section_of(&self, name: &str) -> Option<Option<&'static dyn TaskSection>>;
    /// Every task's name.
    fn names(&self) -> Vec<String>;
    /// The task whose section the table `section` is.
    fn owner_of(&self, section: &str) -> Option<String>;
}

/// What a task's registry entry says of its section.
pub trait TaskSection: Send + Sync {
    /// The table's name (`kitchen`).
    fn name(&self) -> &'static str;
    /// Parses the table from the whole study file `text` (a type error in it is toml's,
    /// located by its span), validates it (keys relative to the table) and returns it as
    /// `config.toml` records it, every default filled in; `Ok(None)` where the file has no
    /// such table.
    fn parse(
        &self,
        text: &str,
        problems: &mut Problems,
    ) -> Result<Option<toml::Value>, toml::de::Error>;
}

/// The section `name` of type `T` (serde's `Default`, `deny_unknown_fields` as every section),
/// checked by `validate`.
pub struct Section<T> {
    pub name: &'static str,
    pub validate: fn(&T, &mut Problems),
    pub kind: PhantomData<fn() -> T>,
}

impl<T: DeserializeOwned + serde::Serialize> TaskSection for Section<T> {
    fn name(&self) -> &'static str {
        self.name
    }

    fn parse(
        &self,
        text: &str,
        problems: &mut Problems,
    ) -> Result<Option<toml::Value>, toml::de::Error> {
        let deserializer = toml::Deserializer::parse(text)?;
        let Some(section) = OneTable::<T>::new(self.name).deserialize(deserializer)? else {
            return Ok(None);
        };
        (self.validate)(&section, &mut problems.section(self.name));
        Ok(Some(
            toml::Value::try_from(&section).expect("a section serializes to TOML"),
        ))
    }
}

impl<T: DeserializeOwned> Section<T> {
    /// The section as its task reads it from a study (`Study::sections`), or `None` where the
    /// study has none.
    pub fn of(&self, study: &super::Study) -> Option<Result<T, toml::de::Error>> {
        study
            .sections
            .get(self.name)
            .map(|value| value.clone().try_into())
    }
}

/// Deserializes the table `name` of a document as `T`, skipping every other table (so that
/// the document's spans locate its errors).
struct OneTable<T> {
    name: &'static str,
    kind: PhantomData<fn() -> T>,
}

impl<T> OneTable<T> {
    fn new(name: &'static str) -> Self {
        Self {
            name,
            kind: PhantomData,
        }
    }
}

impl<'de, T: DeserializeOwned> DeserializeSeed<'de> for OneTable<T> {
    type Value = Option<T>;
    fn deserialize<D: serde::Deserializer<'de>>(
        self,
        deserializer: D,
    ) -> Result<Self::Value, D::Error> {
        deserializer.deserialize_map(self)
    }
}

impl<'de, T: DeserializeOwned> Visitor<'de> for OneTable<T> {
    type Value = Option<T>;

    fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(formatter, "a study file with a [{}] table", self.name)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut found = None;
        while let Some(key) = map.next_key::<String>()? {
            if key == self.name {
                found = Some(map.next_value::<T>()?);
            } else {
                map.next_value::<IgnoredAny>()?;
            }
        }
        Ok(found)
    }
}
