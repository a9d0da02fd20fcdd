//! From element dof lists to global matrices: the sparsity pattern with per-element scatter
//! maps ([`sparsity`]) and the parallel assembly through them ([`assembly`]); loads ([`loading`]), the lumped mass ([`mass`]) and the initial velocities of dynamic steps ([`initial`]); rebar cords as assembly entries on their
//! host elements ([`rebar`]); rigid bodies on reference nodes ([`rigid_body`]; with free and prescribed dofs in explicit steps,
//! [`rigid_mixed`]; in implicit steps, eliminated into the body's dofs, [`rigid_elimination`]); kinematic couplings,
//! executed as rigid bodies ([`coupling`]).

pub mod assembly;
pub mod coupling;
pub mod initial;
pub mod loading;
pub mod mass;
pub mod membrane;
pub mod rebar;
pub mod rigid_body;
pub mod rigid_elimination;
pub mod rigid_mixed;
pub mod sparsity;
pub mod system;
pub mod tie;
