//! Lane groups: the bodies of identical sibling subtrees, four at a time, which ABA carries
//! through the same operations in the lanes of one [`crate::math::lanes::F64x4`].
//!
//! **Why.** A vehicle's rotors are four copies of one subtree (a hub and its blade segments,
//! joints about the same axes); only their poses, inertias and states differ. Taking the j-th
//! body of each copy as the four lanes of *lane group* j, ABA does each operation once for the
//! four (see [`crate::math::lanes`]). Subtrees qualify when they hang from the same parent and
//! have the same shape: the same number of bodies, each with its parent at the same place in
//! the copy, and every joint revolute about the same coordinate axis. Identical siblings beyond a
//! multiple of four, and every other body, stay on the scalar path; both give the same bits.
//!
//! Made when the model is compiled, from the tree's topology and joint axes, with the lanes'
//! constant joint frames and inertias gathered into lanes there; their states are read at each
//! evaluation.

use super::{Body, JointType};
use crate::math::axis::CoordinateAxis;
use crate::math::lanes::{F64x4, LANES};
use crate::math::spatial::{Pose, RigidInertia};

/// A subtree's shape: each member's parent as a place in the subtree (`None` for its root) and
/// its joint's coordinate axis.
type Shape = Vec<(Option<usize>, CoordinateAxis)>;

/// A subtree: its bodies in index order, and its shape.
type Subtree = (Vec<usize>, Shape);

/// The j-th bodies of four identical sibling subtrees.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneGroup {
    /// Body index of each lane.
    pub bodies: [usize; LANES],
    /// Each lane's velocity coordinate (its body's `idx_v`), where the lanes' rates, torques
    /// and accelerations are gathered and scattered: read through the bodies, each was a load
    /// of a far field before the load of the value.
    pub idx_v: [usize; LANES],
    /// Where the lanes' parents are.
    pub parent: LaneParent,
    /// The joints' common axis.
    pub along: CoordinateAxis,
    /// The lanes' joint frames in their parents (`parent_from_joint`) and rigid inertias, as
    /// lanes: constants of the model, gathered here once rather than at every evaluation
    /// (gathering four bodies' values into lanes, an insert per entry, was a fifth of ABA's
    /// first pass).
    pub parent_from_joint: Pose<F64x4>,
    /// See [`LaneGroup::parent_from_joint`].
    pub inertia: RigidInertia<F64x4>,
}

/// The parents of a lane group's bodies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LaneParent {
    /// One scalar body, the parent of all four lanes (the subtrees' common parent).
    Body(usize),
    /// The same lanes of an earlier group (a parent inside the subtrees).
    Group(usize),
}

/// One step of the scalar path's sweep from the leaves to the root, in reverse body order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Backward {
    /// A body on the scalar path.
    Body(usize),
    /// Lane `lane` of group `group` hands its result to its parent, the scalar body `parent`.
    Hand {
        /// The lane's group.
        group: usize,
        /// The lane.
        lane: usize,
        /// The scalar body the group hangs from.
        parent: usize,
    },
}

/// The lane layout of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Lanes {
    /// Groups, parents before children (a group's parent group comes earlier).
    pub groups: Vec<LaneGroup>,
    /// Each body's (group, lane), or `None` for a body on the scalar path.
    pub lane_of: Vec<Option<(usize, usize)>>,
    /// The bodies on the scalar path, in index order (parents first: no scalar body hangs from
    /// a lane, the groups holding whole subtrees).
    pub scalar: Vec<usize>,
    /// The scalar path's leaves-to-root sweep: every scalar body and every hand-over of a
    /// lane to its scalar parent, in reverse body order, the order in which a sweep over all
    /// the bodies would add them. The laned bodies whose parents are groups are not in it.
    ///
    /// Why: a sweep over every body that skipped the laned ones read each one's group from a
    /// different cache line to learn that; on the paper's vehicle this is 5 steps instead
    /// of 21.
    pub backward: Vec<Backward>,
}

impl Lanes {
    /// No lane groups: every one of `n` bodies on the scalar path (the same results, to the
    /// bit; for comparisons and tests).
    pub fn none(n: usize) -> Lanes {
        Lanes {
            groups: Vec::new(),
            lane_of: vec![None; n],
            scalar: (0..n).collect(),
            backward: (0..n).rev().map(Backward::Body).collect(),
        }
    }

    /// [`Lanes::scalar`] and [`Lanes::backward`], from the groups and [`Lanes::lane_of`].
    fn with_sweeps(mut self) -> Lanes {
        let n = self.lane_of.len();
        self.scalar = (0..n).filter(|&i| self.lane_of[i].is_none()).collect();
        self.backward = (0..n)
            .rev()
            .filter_map(|i| match self.lane_of[i] {
                None => Some(Backward::Body(i)),
                Some((group, lane)) => match self.groups[group].parent {
                    LaneParent::Body(parent) => Some(Backward::Hand {
                        group,
                        lane,
                        parent,
                    }),
                    LaneParent::Group(_) => None,
                },
            })
            .collect();
        self
    }

    /// The lane layout of `bodies` (parents before children).
    pub fn of(bodies: &[Body]) -> Lanes {
        let n = bodies.len();
        let mut lanes = Lanes::none(n);
        for p in 0..n {
            if lanes.lane_of[p].is_some() {
                continue;
            }
            // p's children with their subtrees' shapes, in index order.
            let mut kids: Vec<Subtree> = bodies
                .iter()
                .enumerate()
                .filter(|(_, b)| b.parent == Some(p))
                .filter_map(|(c, _)| {
                    let members = subtree(bodies, c);
                    shape(bodies, &members).map(|s| (members, s))
                })
                .collect();
            while let Some((_, first_shape)) = kids.first().cloned() {
                let (same, rest): (Vec<_>, Vec<_>) =
                    kids.into_iter().partition(|(_, s)| *s == first_shape);
                kids = rest;
                for chunk in same.chunks_exact(LANES) {
                    lanes.add_chunk(bodies, p, chunk, &first_shape);
                }
            }
        }
        lanes.with_sweeps()
    }

    /// Lays four subtrees of one shape, children of `p`, into new groups.
    fn add_chunk(
        &mut self,
        all: &[Body],
        p: usize,
        chunk: &[Subtree],
        shape: &[(Option<usize>, CoordinateAxis)],
    ) {
        let base = self.groups.len();
        for (j, &(local_parent, along)) in shape.iter().enumerate() {
            let bodies = std::array::from_fn(|l| chunk[l].0[j]);
            for (l, &b) in bodies.iter().enumerate() {
                self.lane_of[b] = Some((base + j, l));
            }
            self.groups.push(LaneGroup {
                bodies,
                idx_v: bodies.map(|b| all[b].idx_v),
                parent: match local_parent {
                    None => LaneParent::Body(p),
                    Some(k) => LaneParent::Group(base + k),
                },
                along,
                parent_from_joint: Pose::gather(bodies.map(|b| &all[b].parent_from_joint)),
                inertia: RigidInertia::gather(bodies.map(|b| &all[b].inertia)),
            });
        }
    }
}

/// The bodies of the subtree rooted at `c`, in index order (parents before children).
fn subtree(bodies: &[Body], c: usize) -> Vec<usize> {
    let mut inside = vec![false; bodies.len()];
    inside[c] = true;
    let mut members = vec![c];
    for (i, b) in bodies.iter().enumerate().skip(c + 1) {
        if b.parent.is_some_and(|p| inside[p]) {
            inside[i] = true;
            members.push(i);
        }
    }
    members
}

/// The shape of the subtree `members`; `None` if a joint is not revolute about a coordinate axis.
fn shape(bodies: &[Body], members: &[usize]) -> Option<Shape> {
    members
        .iter()
        .enumerate()
        .map(|(j, &m)| {
            let JointType::Revolute {
                along: Some(axis), ..
            } = bodies[m].joint
            else {
                return None;
            };
            let local_parent = match j {
                0 => None,
                _ => Some(members.iter().position(|&x| Some(x) == bodies[m].parent)?),
            };
            Some((local_parent, axis))
        })
        .collect()
}
