//! Layer 4, the rotorcraft: the vehicle's parameters and its builder ([`vehicle`]), which returns
//! the body tree together with its [`layout`] (which body is the structure, which joints are the
//! rotors and flap hinges); blade [`materials`]; the discretised [`blade`] against the continuous
//! beam; blade-element aerodynamics ([`aero`], a [`crate::multibody::Loads`]); hover [`trim`].

pub mod aero;
pub mod blade;
pub mod builder;
pub mod layout;
pub mod materials;
pub mod motor;
pub mod observation;
pub mod trim;
pub mod vehicle;

pub use builder::Vehicle;
pub use layout::VehicleLayout;
