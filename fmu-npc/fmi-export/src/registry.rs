//! The models a binary exports, as one table: the FMI functions instantiate
//! from it, the packer and the documentation generator read it, and generic
//! tests iterate over it. A crate lists its models once:
//!
//! ```ignore
//! pub static MODELS: &[ModelEntry] = &[entry::<Gain>(), entry::<Delay>()];
//! ```

use crate::docs::{html_documentation, markdown_table};
use crate::log::Logger;
use crate::model::{Environment, Model, Standard};
use crate::variables::Table;
use crate::variant::{VARIANT_FILE, Variant, VariantError};
use crate::{fmi2, fmi3};
use std::path::Path;

/// Makes an FMI 2.0 instance of a variant: instance name, logger,
/// loggingOn, environment, variant.
pub type InstantiateFmi2 = fn(
    &str,
    Box<dyn Logger>,
    bool,
    Environment,
    &Variant,
) -> Result<Box<dyn fmi2::Fmu>, VariantError>;

/// Makes an FMI 3.0 co-simulation instance of a variant: instance name,
/// logger, loggingOn, environment, variant.
pub type InstantiateFmi3 = fn(
    &str,
    Box<dyn Logger>,
    bool,
    Environment,
    &Variant,
) -> Result<Box<dyn fmi3::Fmu>, VariantError>;

/// What the generic layer needs of one model, without its type.
#[derive(Clone, Copy)]
pub struct ModelEntry {
    pub identifier: &'static str,
    /// The GUID of its (default variant's) model description.
    pub guid: fn() -> &'static str,
    /// The instantiation token of its (default variant's) FMI 3.0 model
    /// description.
    pub fmi3_token: fn() -> &'static str,
    /// A copy of its variable table.
    pub table: fn() -> Table,
    /// Everything generated from the table, for a variant.
    pub documents: fn(&Variant) -> Result<Documents, VariantError>,
    /// A new FMI 2.0 co-simulation instance of a variant.
    pub instantiate_fmi2: InstantiateFmi2,
    /// A new FMI 3.0 co-simulation instance of a variant.
    pub instantiate_fmi3: InstantiateFmi3,
}

/// The entry of model `M`.
pub const fn entry<M: Model>() -> ModelEntry {
    ModelEntry {
        identifier: M::IDENTIFIER,
        guid: fmi2::description::guid::<M>,
        fmi3_token: fmi3::description::token::<M>,
        table: table::<M>,
        documents: documents::<M>,
        instantiate_fmi2: instantiate_fmi2::<M>,
        instantiate_fmi3: instantiate_fmi3::<M>,
    }
}

fn table<M: Model>() -> Table {
    M::layout().table.clone()
}

fn instantiate_fmi2<M: Model>(
    name: &str,
    logger: Box<dyn Logger>,
    on: bool,
    environment: Environment,
    variant: &Variant,
) -> Result<Box<dyn fmi2::Fmu>, VariantError> {
    let instance = fmi2::Instance::<M>::varied(name, logger, on, environment, variant)?;
    Ok(Box::new(instance))
}

fn instantiate_fmi3<M: Model>(
    name: &str,
    logger: Box<dyn Logger>,
    on: bool,
    environment: Environment,
    variant: &Variant,
) -> Result<Box<dyn fmi3::Fmu>, VariantError> {
    let instance = fmi3::Instance::<M>::varied(name, logger, on, environment, variant)?;
    Ok(Box::new(instance))
}

/// What is generated from one model's table, for one variant.
pub struct Documents {
    pub identifier: &'static str,
    /// The GUID of its model description.
    pub guid: String,
    /// `modelDescription.xml` for FMI 2.0.
    pub model_description: String,
    /// The instantiation token of its FMI 3.0 model description.
    pub fmi3_token: String,
    /// `modelDescription.xml` for FMI 3.0.
    pub fmi3_model_description: String,
    /// The FMU's `documentation/index.html`.
    pub html: String,
    /// The Markdown table of its variables.
    pub markdown: String,
}

fn documents<M: Model>(variant: &Variant) -> Result<Documents, VariantError> {
    let (guid, model_description) = fmi2::description::varied_description::<M>(variant)?;
    let (fmi3_token, fmi3_model_description) = fmi3::description::varied_description::<M>(variant)?;
    Ok(Documents {
        identifier: M::IDENTIFIER,
        html: html_documentation::<M>(variant, &guid)?,
        guid,
        model_description,
        fmi3_token,
        fmi3_model_description,
        markdown: markdown_table::<M>(),
    })
}

/// How `standard` names a model's identifier, and where a variant's file is.
fn terms(standard: Standard) -> (&'static str, &'static str) {
    match standard {
        Standard::Fmi2 => ("fmuGUID", "fmuResourceLocation"),
        Standard::Fmi3 => ("instantiationToken", "resourcePath"),
    }
}

/// The identifier of `documents` in `standard`.
fn identifier_of(documents: &Documents, standard: Standard) -> &str {
    match standard {
        Standard::Fmi2 => &documents.guid,
        Standard::Fmi3 => &documents.fmi3_token,
    }
}

/// The model and variant an FMU whose `standard` identifier is `token` is: a
/// model's default, or the variant its resources folder's [`VARIANT_FILE`]
/// gives, when that variant's identifier is `token`. The error says why
/// neither is.
pub fn find<'r>(
    models: &'r [ModelEntry],
    standard: Standard,
    token: &str,
    resources: Option<&Path>,
) -> Result<(&'r ModelEntry, Variant), String> {
    if let Some(model) = by_token(models, standard, token) {
        return Ok((model, Variant::default()));
    }
    let (token_name, location) = terms(standard);
    let known = || {
        let known: Vec<String> = models
            .iter()
            .map(|m| format!("{} {}", m.identifier, m.token(standard)))
            .collect();
        format!(
            "{token_name} {token} is not one of this binary's models ({})",
            known.join(", ")
        )
    };
    let Some(folder) = resources else {
        return Err(format!(
            "{}, and without {location} there is no resources/{VARIANT_FILE} to name a variant",
            known()
        ));
    };
    let (identifier, variant) = match Variant::read(folder) {
        Ok(Some(found)) => found,
        Ok(None) => {
            return Err(format!(
                "{}, nor a variant (the FMU has no resources/{VARIANT_FILE}): the \
                 modelDescription.xml does not belong to this binary",
                known()
            ));
        }
        Err(e) => return Err(e.to_string()),
    };
    let file = folder.join(VARIANT_FILE).display().to_string();
    let model = by_identifier(models, &identifier).ok_or_else(|| {
        let names: Vec<&str> = models.iter().map(|m| m.identifier).collect();
        format!(
            "{file} names model '{identifier}', which this binary does not hold (it holds {})",
            names.join(", ")
        )
    })?;
    let documents = (model.documents)(&variant).map_err(|e| format!("{file}: {e}"))?;
    let expected = identifier_of(&documents, standard);
    if expected != token {
        return Err(format!(
            "{file} gives the {token_name} {expected} and the model description {token}: the \
             two files do not belong together (was one of them changed?)"
        ));
    }
    Ok((model, variant))
}

impl std::fmt::Debug for ModelEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelEntry")
            .field("identifier", &self.identifier)
            .finish_non_exhaustive()
    }
}

impl ModelEntry {
    /// The identifier of its default variant in `standard`.
    pub fn token(&self, standard: Standard) -> &'static str {
        match standard {
            Standard::Fmi2 => (self.guid)(),
            Standard::Fmi3 => (self.fmi3_token)(),
        }
    }
}

/// The entry of `models` whose GUID is `guid`.
pub fn by_guid<'r>(models: &'r [ModelEntry], guid: &str) -> Option<&'r ModelEntry> {
    by_token(models, Standard::Fmi2, guid)
}

/// The entry of `models` whose `standard` identifier is `token`.
pub fn by_token<'r>(
    models: &'r [ModelEntry],
    standard: Standard,
    token: &str,
) -> Option<&'r ModelEntry> {
    models.iter().find(|m| m.token(standard) == token)
}

/// The entry of `models` named `identifier`.
pub fn by_identifier<'r>(models: &'r [ModelEntry], identifier: &str) -> Option<&'r ModelEntry> {
    models.iter().find(|m| m.identifier == identifier)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::{Counter, MODELS};
    use crate::variables::Start;
    use crate::variant::Timing;

    #[test]
    fn an_fmu_is_a_default_or_the_variant_its_resources_name() {
        let folder = std::env::temp_dir().join(format!("registry-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let (model, variant) = find(
            MODELS,
            Standard::Fmi2,
            crate::fmi2::description::guid::<Counter>(),
            None,
        )
        .unwrap();
        assert_eq!((model.identifier, variant), ("Counter", Variant::default()));

        let mut variant = Variant::with_timing(Timing::Decoupled);
        variant.set_start("Ts", &Start::Real(0.5));
        let documents = (by_identifier(MODELS, "Counter").unwrap().documents)(&variant).unwrap();
        std::fs::write(
            folder.join(VARIANT_FILE),
            variant.to_file("Counter").unwrap(),
        )
        .unwrap();
        let (model, found) = find(MODELS, Standard::Fmi2, &documents.guid, Some(&folder)).unwrap();
        assert_eq!((model.identifier, &found), ("Counter", &variant));

        let other = "{00000000-0000-0000-0000-000000000000}";
        let errors = [
            find(MODELS, Standard::Fmi2, other, None).unwrap_err(),
            find(MODELS, Standard::Fmi2, other, Some(&folder)).unwrap_err(),
        ];
        std::fs::write(folder.join(VARIANT_FILE), "model Gauge\n").unwrap();
        let unknown = find(MODELS, Standard::Fmi2, other, Some(&folder)).unwrap_err();
        std::fs::remove_file(folder.join(VARIANT_FILE)).unwrap();
        let absent = find(MODELS, Standard::Fmi2, other, Some(&folder)).unwrap_err();
        std::fs::remove_dir_all(&folder).unwrap();
        assert!(
            errors[0].contains("without fmuResourceLocation"),
            "{}",
            errors[0]
        );
        assert!(
            errors[1].contains("do not belong together"),
            "{}",
            errors[1]
        );
        assert!(
            unknown.contains("names model 'Gauge', which this binary does not hold"),
            "{unknown}"
        );
        assert!(
            absent.contains("nor a variant (the FMU has no resources/variant.txt)"),
            "{absent}"
        );
        assert!(
            absent.contains(&format!(
                "Counter {}",
                crate::fmi2::description::guid::<Counter>()
            )),
            "{absent}"
        );
    }
}
