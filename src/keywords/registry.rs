//! The keyword registry: every keyword tread reads, with its parameters, where it may appear
//! and the function that decodes it into the model database. Validation, `tread keywords`
//! and `docs/keywords/` come from this one table. Dispatch is an exact key lookup, never a
//! prefix match.

use super::decode::Decoder;
use crate::deck::block::Block;
use std::collections::HashMap;
use std::sync::OnceLock;

/// Where a keyword may appear.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// Model data: outside `*STEP ... *END STEP`.
    Model,
    /// History data: inside a step.
    Step,
    /// Either.
    Anywhere,
    /// An option of one of these keywords: it must follow it (or another of its options),
    /// e.g. `*HYPERELASTIC` after `*MATERIAL`.
    OptionOf(&'static [&'static str]),
}

/// The type of a parameter's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// Present or absent, no value (`NLGEOM` also takes YES/NO: use `Choice`).
    Flag,
    Int,
    Real,
    /// A name of something (set, material, surface); case-insensitive unless quoted.
    Label,
    /// One of the listed values.
    Choice(&'static [&'static str]),
    /// A file name (kept verbatim).
    File,
    /// Free text.
    Text,
}

/// One parameter of a keyword.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    /// Name as documented (`REF NODE`); the key is derived from it.
    pub name: &'static str,
    pub kind: ParamKind,
    pub required: bool,
    pub doc: &'static str,
}

/// Shorthand constructors for the registry tables.
pub const fn param(name: &'static str, kind: ParamKind, doc: &'static str) -> ParamSpec {
    ParamSpec {
        name,
        kind,
        required: false,
        doc,
    }
}

pub const fn required(name: &'static str, kind: ParamKind, doc: &'static str) -> ParamSpec {
    ParamSpec {
        name,
        kind,
        required: true,
        doc,
    }
}

/// How far tread goes with a keyword today.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// Decoded into the model database.
    Model,
    /// Harmless to skip (printing and file-control keywords): a warning, nothing else.
    Ignored,
}

pub type DecodeFn = fn(&Block, &mut Decoder<'_>);

/// The specification of one keyword.
#[derive(Clone, Copy)]
pub struct KeywordSpec {
    /// Name as documented, without `*` (`SOLID SECTION`).
    pub name: &'static str,
    pub placement: Placement,
    pub params: &'static [ParamSpec],
    /// Accept parameters not listed (keywords whose parameter set is open-ended).
    pub open_params: bool,
    /// What the data lines hold.
    pub data: &'static str,
    pub doc: &'static str,
    pub support: Support,
    pub decode: DecodeFn,
}

impl std::fmt::Debug for KeywordSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KeywordSpec")
            .field("name", &self.name)
            .finish()
    }
}

/// A keyword that reads nothing (its data are used elsewhere or it only has an effect on
/// printing).
pub fn decode_nothing(_: &Block, _: &mut Decoder<'_>) {}

/// Every keyword tread knows, from the keyword families.
pub fn all() -> &'static [KeywordSpec] {
    static ALL: OnceLock<Vec<KeywordSpec>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut v = Vec::new();
        for family in super::FAMILIES {
            v.extend_from_slice(family);
        }
        v
    })
}

/// Look up a keyword by key (`SOLIDSECTION`).
pub fn lookup(key: &str) -> Option<&'static KeywordSpec> {
    static INDEX: OnceLock<HashMap<String, usize>> = OnceLock::new();
    let index = INDEX.get_or_init(|| {
        all()
            .iter()
            .enumerate()
            .map(|(i, s)| (crate::deck::normalize::name_key(s.name), i))
            .collect()
    });
    index.get(key).map(|&i| &all()[i])
}

/// Keys of the parameter names of a spec.
pub fn param_key(p: &ParamSpec) -> String {
    crate::deck::normalize::name_key(p.name)
}

/// Whether a keyword is an option of `*MATERIAL` (used by lossless editing to find where a
/// material's definition ends).
pub fn is_material_option(key: &str) -> bool {
    match lookup(key) {
        Some(spec) => match spec.placement {
            Placement::OptionOf(parents) => parents.iter().any(|p| {
                let pk = crate::deck::normalize::name_key(p);
                pk == "MATERIAL" || lookup(&pk).is_some_and(|ps| matches!(ps.placement, Placement::OptionOf(pp) if pp.contains(&"MATERIAL")))
            }),
            _ => false,
        },
        None => false,
    }
}

/// Abaqus and CalculiX keywords that tread does not read yet. A deck using one gets a clear
/// "not supported yet" instead of "unknown keyword".
pub const NOT_YET_SUPPORTED: &[&str] = &[
    "ACOUSTIC MEDIUM",
    "ADAPTIVE MESH",
    "ADAPTIVE MESH CONTROLS",
    "ADD",
    "ANISOTROPIC HYPERELASTIC",
    "BASE MOTION",
    "BEAM GENERAL SECTION",
    "BEAM SECTION",
    "BUCKLE",
    "CFLUX",
    "CFD",
    "CHANGE FRICTION",
    "CHANGE MATERIAL",
    "CHANGE PLASTIC",
    "CHANGE SOLID SECTION",
    "CLEARANCE",
    "COMPLEX FREQUENCY",
    "CONDUCTIVITY",
    "CONNECTOR BEHAVIOR",
    "CONNECTOR SECTION",
    "CONTACT",
    "CONTACT DAMPING",
    "CONTACT FILE",
    "CONTACT INCLUSIONS",
    "COUPLED TEMPERATURE-DISPLACEMENT",
    "CREEP",
    "CRACK PROPAGATION",
    "CYCLIC HARDENING",
    "CYCLIC SYMMETRY MODEL",
    "DEFORMATION PLASTICITY",
    "DEPVAR",
    "DESIGNVARIABLES",
    "DFLUX",
    "DISTRIBUTION",
    "DSFLUX",
    "ELECTRICAL CONDUCTIVITY",
    "ELECTROMAGNETICS",
    "EXPANSION",
    "FACE PRINT",
    "FILM",
    "FILM PROPERTY",
    "FLUID CONSTANTS",
    "FLUID SECTION",
    "FREQUENCY",
    "GAP",
    "GAP CONDUCTANCE",
    "GAP HEAT GENERATION",
    "GEOMETRIC TOLERANCE",
    "GREEN",
    "HEAT TRANSFER",
    "HYPERFOAM",
    "INITIAL STRAIN INCREASE",
    "MAGNETIC PERMEABILITY",
    "MASS FLOW",
    "MATRIX",
    "MATRIX ASSEMBLE",
    "MODAL DAMPING",
    "MODAL DYNAMIC",
    "MODEL CHANGE",
    "MPC",
    "NETWORK MPC",
    "NO ANALYSIS",
    "NODAL THICKNESS",
    "NORMAL",
    "OBJECTIVE",
    "PLASTIC",
    "PRE-TENSION SECTION",
    "RADIATE",
    "REFINE MESH",
    "RETAINED NODAL DOFS",
    "SECTION PRINT",
    "SELECT CYCLIC SYMMETRY MODES",
    "SENSITIVITY",
    "SHELL SECTION",
    "SPECIFIC GAS CONSTANT",
    "SPECIFIC HEAT",
    "STEADY STATE DYNAMICS",
    "SUBMODEL",
    "SUBSTRUCTURE GENERATE",
    "SUBSTRUCTURE MATRIX OUTPUT",
    "TEMPERATURE",
    "TIME POINTS",
    "TRANSFORM",
    "UNCOUPLED TEMPERATURE-DISPLACEMENT",
    "USER ELEMENT",
    "USER MATERIAL",
    "USER SECTION",
    "VALUE",
    "VIEWFACTOR",
    "VISCO",
    "BEAM SECTION GENERATE",
    "FEASIBLE DIRECTION",
    "CONSTRAINT",
    "ROBUSTNESS",
    "STATIC PERTURBATION",
    "ELECTROMAGNETIC",
    "CRACK",
    "CHANGE SURFACE BEHAVIOR",
    "CHANGE CONTACT",
    "FLUID",
    "DEFORMATION",
    "THERMAL",
    "GASKET SECTION",
    "GASKET BEHAVIOR",
    "FREQUENCY PRINT",
    "SHELL GENERAL SECTION",
    "UNCOUPLED TEMPERATURE DISPLACEMENT",
    "COUPLED TEMPERATURE DISPLACEMENT",
    "PLANE",
    "TIME POINTS",
];

/// Whether a key names a known Abaqus/CalculiX keyword that tread does not read yet.
pub fn is_not_yet_supported(key: &str) -> bool {
    static SET: OnceLock<std::collections::HashSet<String>> = OnceLock::new();
    SET.get_or_init(|| {
        NOT_YET_SUPPORTED
            .iter()
            .map(|s| crate::deck::normalize::name_key(s))
            .collect()
    })
    .contains(key)
}
