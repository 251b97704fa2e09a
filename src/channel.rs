//! The dissipation channels of the energy budget (physics.md §8): the one list used by the
//! force pass's bookings, the budget, the time series rows and their CSV/JSON headers.
//!
//! `cap`: earlier builds carried a seventh channel, "LAMMPS family: cap losses not attributed
//! to one of the channels above". No kernel ever wrote it: the LAMMPS-family springs book every
//! cap loss into the channel of their effect (sliding, rolling, twisting; see
//! `contact::lammps_tangential`), so it was zero in every output. It is no channel any more; the
//! outputs that showed it keep the key with the value 0 ([`LEGACY_CAP_KEY`],
//! [`LEGACY_CAP_COLUMN`]) so that files and JSON stay as they were for their readers.

use serde::ser::{Serialize, SerializeStruct, Serializer};
use std::ops::{Index, IndexMut};

/// One dissipation channel (J booked per contact and step).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Contact make/break (normal hysteresis): −U(δ₁) at creation, U(break) + springs at
    /// break; and the plastic work of the Thornton–Ning normal model.
    Hysteresis,
    /// Normal damping.
    Damping,
    /// Sliding (inelastic pointer readjustment / cap resets and tangential damping).
    Sliding,
    /// Rolling.
    Rolling,
    /// Twisting.
    Twisting,
    /// LAMMPS family: ½ξ²Δk from stiffness changes at fixed history.
    StiffnessChange,
}

/// Key of the always-zero `cap` entry kept in the JSON of a [`Channels`] (see the module doc).
pub const LEGACY_CAP_KEY: &str = "cap";
/// Column of the always-zero `cap` entry kept in energy.csv (see the module doc).
pub const LEGACY_CAP_COLUMN: &str = "dissipated_cap";

impl Channel {
    /// Number of channels.
    pub const COUNT: usize = 6;
    /// Every channel, in the order of the outputs and of the budget's sum.
    pub const ALL: [Channel; Channel::COUNT] = [
        Channel::Hysteresis,
        Channel::Damping,
        Channel::Sliding,
        Channel::Rolling,
        Channel::Twisting,
        Channel::StiffnessChange,
    ];

    /// Position in [`Channel::ALL`].
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// JSON key and CSV column of a channel series ("hysteresis", ...).
    pub const fn name(self) -> &'static str {
        match self {
            Channel::Hysteresis => "hysteresis",
            Channel::Damping => "damping",
            Channel::Sliding => "sliding",
            Channel::Rolling => "rolling",
            Channel::Twisting => "twisting",
            Channel::StiffnessChange => "stiffness_change",
        }
    }

    /// Column of the channel in the energy and run tables ("dissipated_hysteresis", ...).
    pub const fn column(self) -> &'static str {
        match self {
            Channel::Hysteresis => "dissipated_hysteresis",
            Channel::Damping => "dissipated_damping",
            Channel::Sliding => "dissipated_sliding",
            Channel::Rolling => "dissipated_rolling",
            Channel::Twisting => "dissipated_twisting",
            Channel::StiffnessChange => "dissipated_stiffness_change",
        }
    }

    /// Column of the channel's share of the impact energy in comparisons ("share_hysteresis", ...).
    pub const fn share_column(self) -> &'static str {
        match self {
            Channel::Hysteresis => "share_hysteresis",
            Channel::Damping => "share_damping",
            Channel::Sliding => "share_sliding",
            Channel::Rolling => "share_rolling",
            Channel::Twisting => "share_twisting",
            Channel::StiffnessChange => "share_stiffness_change",
        }
    }

    /// Human-readable name (plot legends).
    pub const fn label(self) -> &'static str {
        match self {
            Channel::StiffnessChange => "stiffness change",
            c => c.name(),
        }
    }

    /// The channel of a [`Channel::name`] or [`Channel::column`].
    pub fn from_key(key: &str) -> Option<Channel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name() == key || c.column() == key)
    }
}

/// One value per channel (J), e.g. the energy dissipated so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Channels([f64; Channel::COUNT]);

/// Energy dissipated so far, per channel (J).
pub type Dissipation = Channels;

impl Channels {
    /// All zero.
    pub const ZERO: Channels = Channels([0.0; Channel::COUNT]);

    /// From the values in [`Channel::ALL`] order.
    pub const fn from_array(values: [f64; Channel::COUNT]) -> Self {
        Channels(values)
    }

    /// The values in [`Channel::ALL`] order.
    pub const fn to_array(self) -> [f64; Channel::COUNT] {
        self.0
    }

    /// Sum over channels, in [`Channel::ALL`] order.
    pub fn total(&self) -> f64 {
        let mut s = self.0[0];
        for x in &self.0[1..] {
            s += x;
        }
        s
    }

    /// Add `o` channel by channel.
    #[inline]
    pub fn add(&mut self, o: &Channels) {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
    }

    /// Each value mapped through `f`.
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Channels(self.0.map(f))
    }

    /// (channel, value) pairs in [`Channel::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Channel, f64)> + '_ {
        Channel::ALL.into_iter().zip(self.0)
    }

    /// Serialise the channels as fields `column(c)` of a struct being serialised (flat rows:
    /// the CSV writer takes no nested structs).
    pub fn serialize_columns<S: SerializeStruct>(&self, s: &mut S) -> Result<(), S::Error> {
        for (c, x) in self.iter() {
            s.serialize_field(c.column(), &x)?;
        }
        Ok(())
    }
}

impl Index<Channel> for Channels {
    type Output = f64;
    #[inline]
    fn index(&self, c: Channel) -> &f64 {
        &self.0[c.index()]
    }
}

impl IndexMut<Channel> for Channels {
    #[inline]
    fn index_mut(&mut self, c: Channel) -> &mut f64 {
        &mut self.0[c.index()]
    }
}

impl Serialize for Channels {
    /// `{"hysteresis": .., ..., "stiffness_change": .., "cap": 0.0}` (the legacy key, see the
    /// module doc).
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("Dissipation", Channel::COUNT + 1)?;
        for (c, x) in self.iter() {
            s.serialize_field(c.name(), &x)?;
        }
        s.serialize_field(LEGACY_CAP_KEY, &0.0f64)?;
        s.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_columns_and_indices_follow_all() {
        for (k, c) in Channel::ALL.into_iter().enumerate() {
            assert_eq!(c.index(), k);
            assert_eq!(c.column(), format!("dissipated_{}", c.name()));
            assert_eq!(Channel::from_key(c.name()), Some(c));
            assert_eq!(Channel::from_key(c.column()), Some(c));
        }
        assert_eq!(Channel::from_key(LEGACY_CAP_KEY), None);
    }

    #[test]
    fn json_keys_are_the_historical_ones() {
        let mut d = Channels::ZERO;
        d[Channel::Damping] = 1.5;
        let j = serde_json::to_string(&d).unwrap();
        assert_eq!(
            j,
            "{\"hysteresis\":0.0,\"damping\":1.5,\"sliding\":0.0,\"rolling\":0.0,\
             \"twisting\":0.0,\"stiffness_change\":0.0,\"cap\":0.0}"
        );
    }

    #[test]
    fn total_sums_in_channel_order() {
        let v = [1e-30, 1.0, -1.0, 3e-17, 2.5, 1e-3];
        let d = Channels::from_array(v);
        assert_eq!(
            d.total().to_bits(),
            (v[0] + v[1] + v[2] + v[3] + v[4] + v[5]).to_bits()
        );
    }
}
