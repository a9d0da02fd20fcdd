//! Nodes, elements and their sets: the geometry of the model database.
//!
//! Users address nodes and elements by label (`NodeLabel`); solver code uses dense indices
//! (`NodeIx`). Labels are unique across the flattened model: instances of parts get fresh
//! labels, and the instance-local label is kept for display and look-up (`Tire-1.17`).

use super::element_type::ElementType;
use super::label_index::LabelIndex;
use crate::deck::source::Span;
use std::collections::HashMap;

/// A node label as written in the deck.
pub type NodeLabel = u32;
/// An element label as written in the deck.
pub type ElemLabel = u32;
/// Dense node index (0..n_nodes).
pub type NodeIx = u32;
/// Dense element index (0..n_elements).
pub type ElemIx = u32;

/// All nodes, in definition order.
#[derive(Clone, Debug, Default)]
pub struct Nodes {
    pub labels: Vec<NodeLabel>,
    pub coords: Vec<[f64; 3]>,
    /// The data line that defined each node.
    pub origin: Vec<Span>,
    index: LabelIndex,
}

impl Nodes {
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    pub fn reserve(&mut self, n: usize) {
        self.labels.reserve(n);
        self.coords.reserve(n);
        self.origin.reserve(n);
        self.index.reserve(n);
    }

    /// Add a node; a label defined twice returns the index of the first definition.
    pub fn add(&mut self, label: NodeLabel, x: [f64; 3], origin: Span) -> Result<NodeIx, NodeIx> {
        let ix = self.labels.len() as NodeIx;
        self.index.insert(label, ix)?;
        self.labels.push(label);
        self.coords.push(x);
        self.origin.push(origin);
        Ok(ix)
    }

    pub fn index_of(&self, label: NodeLabel) -> Option<NodeIx> {
        self.index.get(label)
    }

    pub fn max_label(&self) -> NodeLabel {
        self.labels.iter().copied().max().unwrap_or(0)
    }
}

/// All elements, in definition order; connectivity as dense node indices.
#[derive(Clone, Debug, Default)]
pub struct Elements {
    pub labels: Vec<ElemLabel>,
    pub types: Vec<ElementType>,
    /// `conn[offsets[e]..offsets[e+1]]` are element e's nodes.
    pub offsets: Vec<u32>,
    pub conn: Vec<NodeIx>,
    pub origin: Vec<Span>,
    index: LabelIndex,
}

impl Elements {
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    pub fn reserve(&mut self, n: usize, nodes_per: usize) {
        self.labels.reserve(n);
        self.types.reserve(n);
        self.offsets.reserve(n + 1);
        self.conn.reserve(n * nodes_per);
        self.origin.reserve(n);
        self.index.reserve(n);
    }

    /// Add an element; a label defined twice returns the index of the first definition.
    pub fn add(
        &mut self,
        label: ElemLabel,
        ty: ElementType,
        nodes: &[NodeIx],
        origin: Span,
    ) -> Result<ElemIx, ElemIx> {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        let ix = self.labels.len() as ElemIx;
        self.index.insert(label, ix)?;
        self.labels.push(label);
        self.types.push(ty);
        self.conn.extend_from_slice(nodes);
        self.offsets.push(self.conn.len() as u32);
        self.origin.push(origin);
        Ok(ix)
    }

    pub fn nodes(&self, e: ElemIx) -> &[NodeIx] {
        let e = e as usize;
        &self.conn[self.offsets[e] as usize..self.offsets[e + 1] as usize]
    }

    pub fn index_of(&self, label: ElemLabel) -> Option<ElemIx> {
        self.index.get(label)
    }

    /// Count of elements per type, ordered by type.
    pub fn count_by_type(&self) -> Vec<(ElementType, usize)> {
        let mut m: std::collections::BTreeMap<ElementType, usize> = Default::default();
        for t in &self.types {
            *m.entry(*t).or_default() += 1;
        }
        m.into_iter().collect()
    }
}

/// A named set of nodes or elements (dense indices, no duplicates, definition order).
#[derive(Clone, Debug)]
pub struct Set {
    /// Lookup key (upper case unless the name was quoted).
    pub key: String,
    /// Display name as written (`Bead-Nodes`, or `Tire-1.BEAD` for an instance's set).
    pub name: String,
    pub members: Vec<u32>,
    /// The keyword line(s) that defined or extended the set.
    pub origin: Vec<Span>,
}

/// Named sets with case-insensitive keys.
#[derive(Clone, Debug, Default)]
pub struct Sets {
    by_key: HashMap<String, usize>,
    pub sets: Vec<Set>,
}

impl Sets {
    /// The set with this key, created empty if new. Returns its index.
    pub fn entry(&mut self, key: &str, display: &str, origin: Span) -> usize {
        if let Some(&i) = self.by_key.get(key) {
            self.sets[i].origin.push(origin);
            return i;
        }
        self.sets.push(Set {
            key: key.to_string(),
            name: display.to_string(),
            members: Vec::new(),
            origin: vec![origin],
        });
        self.by_key.insert(key.to_string(), self.sets.len() - 1);
        self.sets.len() - 1
    }

    pub fn get(&self, key: &str) -> Option<&Set> {
        self.by_key.get(key).map(|&i| &self.sets[i])
    }

    pub fn index_of(&self, key: &str) -> Option<usize> {
        self.by_key.get(key).copied()
    }

    pub fn len(&self) -> usize {
        self.sets.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sets.is_empty()
    }

    /// Display names of all sets (for "did you mean").
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.sets.iter().map(|s| s.name.as_str())
    }

    /// Add members, skipping those already present.
    pub fn add_members(&mut self, set: usize, members: impl IntoIterator<Item = u32>) {
        let s = &mut self.sets[set];
        if s.members.is_empty() {
            s.members.extend(members);
            let mut seen = std::collections::HashSet::with_capacity(s.members.len());
            s.members.retain(|m| seen.insert(*m));
        } else {
            let mut seen: std::collections::HashSet<u32> = s.members.iter().copied().collect();
            for m in members {
                if seen.insert(m) {
                    s.members.push(m);
                }
            }
        }
    }
}

/// The mesh: nodes, elements and their sets.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub nodes: Nodes,
    pub elements: Elements,
    pub nsets: Sets,
    pub elsets: Sets,
    /// Part instances flattened into this mesh (empty without `*PART`/`*INSTANCE`).
    pub instances: Instances,
}

/// A data-line reference to nodes: one node or a node set (by index into `Mesh::nsets`).
/// Set membership is complete only after decoding has finished (sets resolve last).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeRef {
    Node(NodeIx),
    Set(usize),
}

/// A data-line reference to elements: one element or an element set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElemRef {
    Element(ElemIx),
    Set(usize),
}

impl Mesh {
    /// The node indices a reference stands for.
    pub fn nodes_of(&self, r: NodeRef) -> Vec<NodeIx> {
        match r {
            NodeRef::Node(n) => vec![n],
            NodeRef::Set(s) => self.nsets.sets[s].members.clone(),
        }
    }

    /// The element indices a reference stands for.
    pub fn elements_of(&self, r: ElemRef) -> Vec<ElemIx> {
        match r {
            ElemRef::Element(e) => vec![e],
            ElemRef::Set(s) => self.elsets.sets[s].members.clone(),
        }
    }
}

/// Labels generated for part instances start here. Deck labels are at most `i32::MAX`
/// (Abaqus' limit), so generated labels can never clash with a label written at the
/// assembly level.
pub const INSTANCE_LABEL_BASE: u32 = 1 << 31;

/// One `*INSTANCE` of a `*PART`, flattened into the mesh (Abaqus Analysis User's Guide,
/// "Defining an assembly"). Its nodes and elements occupy contiguous index ranges; its
/// global labels are `INSTANCE_LABEL_BASE + label_offset + local label`.
#[derive(Clone, Debug)]
pub struct Instance {
    /// Name as written (`Tire-1`).
    pub name: String,
    /// Lookup key of the name.
    pub key: String,
    /// Name of the part it copies, as written.
    pub part: String,
    pub nodes: std::ops::Range<NodeIx>,
    pub elements: std::ops::Range<ElemIx>,
    pub label_offset: u32,
    /// The data lines as read (translation, rotation axis and angle).
    pub placement: super::part::Placement,
    /// The model's entries that are this instance's copies of the part's definitions.
    pub copies: super::part::ListRanges,
    /// The `*INSTANCE` keyword line.
    pub origin: Span,
}

impl Instance {
    /// Global label of an instance-local label.
    pub fn global_label(&self, local: u32) -> Option<u32> {
        INSTANCE_LABEL_BASE
            .checked_add(self.label_offset)?
            .checked_add(local)
    }

    /// Instance-local label of a global label.
    pub fn local_label(&self, global: u32) -> u32 {
        global - INSTANCE_LABEL_BASE - self.label_offset
    }
}

/// The part instances of an assembly, in definition order (empty for decks without parts).
#[derive(Clone, Debug, Default)]
pub struct Instances {
    pub list: Vec<Instance>,
    by_key: HashMap<String, usize>,
}

impl Instances {
    pub fn add(&mut self, instance: Instance) -> usize {
        self.by_key.insert(instance.key.clone(), self.list.len());
        self.list.push(instance);
        self.list.len() - 1
    }

    pub fn index_of(&self, key: &str) -> Option<usize> {
        self.by_key.get(key).copied()
    }

    pub fn get(&self, key: &str) -> Option<&Instance> {
        self.index_of(key).map(|i| &self.list[i])
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.list.iter().map(|i| i.name.as_str())
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The instance a node index belongs to (ranges are sorted: instances are appended).
    pub fn of_node(&self, n: NodeIx) -> Option<&Instance> {
        self.position_of_node(n).map(|i| &self.list[i])
    }

    /// The instance an element index belongs to.
    pub fn of_element(&self, e: ElemIx) -> Option<&Instance> {
        self.position_of_element(e).map(|i| &self.list[i])
    }

    /// Index into `list` of the instance a node index belongs to.
    pub fn position_of_node(&self, n: NodeIx) -> Option<usize> {
        let i = self.list.partition_point(|x| x.nodes.end <= n);
        self.list.get(i).filter(|x| x.nodes.contains(&n)).map(|_| i)
    }

    /// Index into `list` of the instance an element index belongs to.
    pub fn position_of_element(&self, e: ElemIx) -> Option<usize> {
        let i = self.list.partition_point(|x| x.elements.end <= e);
        self.list
            .get(i)
            .filter(|x| x.elements.contains(&e))
            .map(|_| i)
    }
}

impl Mesh {
    /// A node as the user knows it: `17`, or `Tire-1.17` for a node of an instance.
    pub fn node_display(&self, n: NodeIx) -> String {
        let label = self.nodes.labels.get(n as usize).copied().unwrap_or(0);
        match self.instances.of_node(n) {
            Some(i) => format!("{}.{}", i.name, i.local_label(label)),
            None => label.to_string(),
        }
    }

    /// An element as the user knows it: `17`, or `Tire-1.17`.
    pub fn element_display(&self, e: ElemIx) -> String {
        let label = self.elements.labels.get(e as usize).copied().unwrap_or(0);
        match self.instances.of_element(e) {
            Some(i) => format!("{}.{}", i.name, i.local_label(label)),
            None => label.to_string(),
        }
    }

    /// Node index of `instance.local` (instance given by key).
    pub fn instance_node(&self, instance_key: &str, local: u32) -> Option<NodeIx> {
        let label = self.instances.get(instance_key)?.global_label(local)?;
        self.nodes.index_of(label)
    }

    /// Element index of `instance.local`.
    pub fn instance_element(&self, instance_key: &str, local: u32) -> Option<ElemIx> {
        let label = self.instances.get(instance_key)?.global_label(local)?;
        self.elements.index_of(label)
    }
}

/// The placement of a part instance: x ↦ R (x + t − a) + a, a translation t followed by
/// a rotation R about an axis through a (Abaqus `*INSTANCE` data lines).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMotion {
    pub translation: [f64; 3],
    pub rotation: [[f64; 3]; 3],
    pub axis_point: [f64; 3],
}

impl Default for RigidMotion {
    fn default() -> Self {
        RigidMotion {
            translation: [0.0; 3],
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            axis_point: [0.0; 3],
        }
    }
}

impl RigidMotion {
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        let mut d = [0.0; 3];
        for k in 0..3 {
            d[k] = x[k] + self.translation[k] - self.axis_point[k];
        }
        let r = &self.rotation;
        let mut y = [0.0; 3];
        for k in 0..3 {
            y[k] = r[k][0] * d[0] + r[k][1] * d[1] + r[k][2] * d[2] + self.axis_point[k];
        }
        y
    }
}

/// Rotation matrix about a unit axis by an angle (Rodrigues' formula).
pub fn axis_angle(axis: [f64; 3], angle_rad: f64) -> [[f64; 3]; 3] {
    let [x, y, z] = axis;
    let (s, c) = angle_rad.sin_cos();
    let t = 1.0 - c;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}
