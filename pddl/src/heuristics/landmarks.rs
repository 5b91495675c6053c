//! Landmarks: facts (or disjunctions of facts) every plan makes true at some point, found by
//! back-chaining from the goal as Richter, Helmert & Westphal (2008) do (Fast Downward's
//! `lm_rhw`), with the greedy-necessary orderings between them.
//!
//! Every goal fact is a landmark. For a landmark L not true initially, its *first achievers*
//! are the operators adding L that are applicable in the relaxed exploration from the initial
//! state that never makes L true; a fact every first achiever needs is a landmark ordered
//! greedy-necessarily before L, and so is a disjunction of at most four facts of one predicate
//! when every first achiever needs one of them. New landmarks are back-chained in turn.
//! The relaxation is the heuristics' own (conditional effects as extra preconditions, axioms as
//! free operators, negative conditions ignored). Cycles of orderings are broken, so every
//! landmark can be reached.
//!
//! Reasonable orderings follow (Hoffmann, Porteous & Sebastia 2004, as Fast Downward's
//! `lm_reasonable_orders_hps` approximates them): B must not be achieved before A when A
//! *interferes* with B — achieving A is impossible while B holds, because A and B are mutex,
//! or because every achiever of A adds a fact mutex with B or deletes B. A goal landmark comes
//! after every other fact landmark interfering with it; a landmark ordered greedy-necessarily
//! before some C comes after C's other parents and their ancestors that interfere with it.
//! Mutexes are the task's [mutex groups](Task::mutex_groups).
//!
//! Not done here (Fast Downward does them): landmarks from domain transition graphs and
//! natural orderings.
//!
//! ```
//! use apf_pddl::heuristics::landmarks::LandmarkGraph;
//! use apf_pddl::task::{FactId, Operator, Task};
//! // a -> b -> c: `b` is a landmark of the goal `c`, ordered before it.
//! let ab = Operator::new("(ab)", vec![FactId(0)], vec![FactId(1)], vec![], 1);
//! let bc = Operator::new("(bc)", vec![FactId(1)], vec![FactId(2)], vec![], 1);
//! let names = vec!["(a)".into(), "(b)".into(), "(c)".into()];
//! let task = Task::new(names, vec![ab, bc], vec![FactId(0)], vec![FactId(2)]).unwrap();
//! let graph = LandmarkGraph::rhw(&task);
//! assert_eq!(graph.landmarks.len(), 3); // c (goal), b, and a (true initially)
//! let b = graph.landmarks.iter().position(|l| l.facts == [FactId(1)]).unwrap();
//! let c = graph.landmarks.iter().position(|l| l.facts == [FactId(2)]).unwrap();
//! assert_eq!(graph.parents[c], [b as u32]);
//! ```

use super::lists::{for_each_true, Lists};
use crate::task::{FactId, OperatorId, Task};
use std::collections::HashMap;

/// Disjunctive landmarks larger than this are not kept (Fast Downward's limit).
const MAX_DISJUNCTION: usize = 4;

/// A landmark: one of its facts holds at some point of every plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Landmark {
    /// Its facts, sorted: one for a fact landmark, several for a disjunctive one.
    pub facts: Vec<FactId>,
    /// Whether it is a goal fact.
    pub goal: bool,
}

/// Landmarks with their orderings.
#[derive(Clone, Debug, Default)]
pub struct LandmarkGraph {
    /// The landmarks; the goal facts first.
    pub landmarks: Vec<Landmark>,
    /// For each landmark, those ordered greedy-necessarily before it.
    pub parents: Vec<Vec<u32>>,
    /// For each landmark, those it is ordered before.
    pub children: Vec<Vec<u32>>,
    /// For each landmark, the operators that add one of its facts.
    pub achievers: Vec<Vec<OperatorId>>,
    /// For each landmark, its *first achievers*: the achievers applicable in the relaxed
    /// exploration from the initial state that never makes the landmark true. Whichever plan
    /// first makes a landmark true does so with one of them. All achievers for a landmark true
    /// initially; none for one the relaxation cannot reach.
    pub first_achievers: Vec<Vec<OperatorId>>,
    /// For each landmark, the fact landmarks ordered reasonably before it (see the
    /// [module](self)); they may close cycles.
    pub reasonable: Vec<Vec<u32>>,
}

/// The relaxed task landmark generation explores: one unary operator per effect group.
struct Relaxed {
    precondition: Lists,
    add: Lists,
    /// The task operator each comes from; `None` for an axiom.
    origin: Vec<Option<OperatorId>>,
    /// For each fact, the unary operators it is a precondition of.
    precondition_of: Lists,
    /// For each fact, the unary operators adding it.
    achievers: Lists,
}

impl Relaxed {
    fn new(task: &Task) -> Self {
        let (mut pre, mut add, mut origin) = (Vec::new(), Vec::new(), Vec::new());
        let ids = |facts: &[FactId]| facts.iter().map(|f| f.0).collect::<Vec<u32>>();
        for (index, op) in task.operators.iter().enumerate() {
            let id = Some(OperatorId(index as u32));
            pre.push(ids(&op.precondition));
            add.push(ids(&op.add));
            origin.push(id);
            for effect in &op.conditional {
                let mut condition = ids(&op.precondition);
                condition.extend(effect.condition.iter().map(|f| f.0));
                condition.sort_unstable();
                condition.dedup();
                pre.push(condition);
                add.push(ids(&effect.add));
                origin.push(id);
            }
        }
        for axiom in &task.axioms {
            pre.push(ids(&axiom.condition));
            add.push(vec![axiom.head.0]);
            origin.push(None);
        }
        let precondition = Lists::from_rows(pre.iter().map(Vec::as_slice));
        let add = Lists::from_rows(add.iter().map(Vec::as_slice));
        Relaxed {
            precondition_of: precondition.inverse(task.facts.len()),
            achievers: add.inverse(task.facts.len()),
            precondition,
            add,
            origin,
        }
    }

    /// Which facts the relaxed exploration from `initial` reaches without ever adding a fact
    /// in `excluded`.
    fn reachable_without(&self, initial: &[u64], facts: usize, excluded: &[bool]) -> Vec<bool> {
        let mut reached = vec![false; facts];
        let mut unsatisfied: Vec<u32> = (0..self.precondition.len())
            .map(|op| self.precondition.get(op).len() as u32)
            .collect();
        let mut pending = Vec::new();
        for_each_true(initial, facts, |fact| {
            reached[fact as usize] = true;
            pending.push(fact);
        });
        let fire = |op: usize, reached: &mut Vec<bool>, pending: &mut Vec<u32>| {
            let adds = self.add.get(op);
            if adds.iter().any(|&f| excluded[f as usize]) {
                return;
            }
            for &fact in adds {
                if !reached[fact as usize] {
                    reached[fact as usize] = true;
                    pending.push(fact);
                }
            }
        };
        for (op, &count) in unsatisfied.iter().enumerate() {
            if count == 0 {
                fire(op, &mut reached, &mut pending);
            }
        }
        while let Some(fact) = pending.pop() {
            for &op in self.precondition_of.get(fact as usize) {
                unsatisfied[op as usize] -= 1;
                if unsatisfied[op as usize] == 0 {
                    fire(op as usize, &mut reached, &mut pending);
                }
            }
        }
        reached
    }
}

impl Relaxed {
    /// The h^1 landmarks of the goal (Keyder, Richter & Helmert 2010, `m` = 1): the facts on
    /// every relaxed path to a goal fact. A fact true initially is its own only landmark; for
    /// any other fact p, its landmarks are p and those every relaxed achiever of p needs
    /// (the union of its preconditions' landmarks), intersected over p's achievers until
    /// nothing changes. Empty when a goal is relaxed unreachable.
    fn h1_landmarks(&self, task: &Task, initial: &[u64]) -> Vec<FactId> {
        let facts = task.facts.len();
        let words = facts.div_ceil(64).max(1);
        // Per fact, its landmark set; meaningful once `reached`.
        let mut label = vec![0u64; facts * words];
        let mut reached = vec![false; facts];
        let mut unsatisfied: Vec<u32> = (0..self.precondition.len())
            .map(|op| self.precondition.get(op).len() as u32)
            .collect();
        let mut pending: Vec<u32> = Vec::new();
        let mut queued = vec![false; self.precondition.len()];
        let enqueue = |op: u32, pending: &mut Vec<u32>, queued: &mut [bool]| {
            if !queued[op as usize] {
                queued[op as usize] = true;
                pending.push(op);
            }
        };
        let mut newly = Vec::new();
        for_each_true(initial, facts, |fact| newly.push(fact));
        for &fact in &newly {
            reached[fact as usize] = true;
            label[fact as usize * words + fact as usize / 64] |= 1 << (fact % 64);
            for &op in self.precondition_of.get(fact as usize) {
                unsatisfied[op as usize] -= 1;
            }
        }
        let mut changed = newly;
        for (op, &count) in unsatisfied.iter().enumerate() {
            if count == 0 {
                enqueue(op as u32, &mut pending, &mut queued);
            }
        }
        let (mut union, mut offer) = (vec![0u64; words], vec![0u64; words]);
        loop {
            for fact in changed.drain(..) {
                for &op in self.precondition_of.get(fact as usize) {
                    if unsatisfied[op as usize] == 0 {
                        enqueue(op, &mut pending, &mut queued);
                    }
                }
            }
            let Some(op) = pending.pop() else { break };
            queued[op as usize] = false;
            union.fill(0);
            for &q in self.precondition.get(op as usize) {
                let row = &label[q as usize * words..(q as usize + 1) * words];
                union.iter_mut().zip(row).for_each(|(u, l)| *u |= l);
            }
            for &p in self.add.get(op as usize) {
                if crate::task::holds(initial, FactId(p)) {
                    continue;
                }
                offer.copy_from_slice(&union);
                offer[p as usize / 64] |= 1 << (p % 64);
                let row = &mut label[p as usize * words..(p as usize + 1) * words];
                if !reached[p as usize] {
                    reached[p as usize] = true;
                    row.copy_from_slice(&offer);
                    for &next in self.precondition_of.get(p as usize) {
                        unsatisfied[next as usize] -= 1;
                        if unsatisfied[next as usize] == 0 {
                            enqueue(next, &mut pending, &mut queued);
                        }
                    }
                } else {
                    let before: u32 = row.iter().map(|w| w.count_ones()).sum();
                    row.iter_mut().zip(&offer).for_each(|(l, o)| *l &= o);
                    let after: u32 = row.iter().map(|w| w.count_ones()).sum();
                    if after == before {
                        continue;
                    }
                }
                changed.push(p);
            }
        }
        if task.goal.iter().any(|g| !reached[g.index()]) {
            return Vec::new();
        }
        union.fill(0);
        for goal in &task.goal {
            let row = &label[goal.index() * words..(goal.index() + 1) * words];
            union.iter_mut().zip(row).for_each(|(u, l)| *u |= l);
        }
        let mut landmarks = Vec::new();
        for_each_true(&union, facts, |fact| landmarks.push(FactId(fact)));
        landmarks
    }
}

impl LandmarkGraph {
    /// The RHW landmarks of `task` (see the [module](self)).
    pub fn rhw(task: &Task) -> Self {
        Self::generate(task, false)
    }

    /// The RHW landmarks of `task` with its h^1 landmarks ([`h1_landmarks`]) merged in, as
    /// Fast Downward's admissible configurations take `lm_merged([lm_rhw(), lm_hm(m=1)])`:
    /// the h^1 landmarks join the goals as fact landmarks RHW back-chains from, so they get
    /// first achievers and greedy-necessary parents like the rest, and no disjunctive
    /// landmark contains them.
    pub fn rhw_h1(task: &Task) -> Self {
        Self::generate(task, true)
    }

    fn generate(task: &Task, h1: bool) -> Self {
        let relaxed = Relaxed::new(task);
        let facts = task.facts.len();
        let initial = task.initial_state();
        let predicate = |fact: u32| {
            let name = &task.facts[fact as usize];
            name.trim_start_matches('(')
                .split_whitespace()
                .next()
                .unwrap_or_default()
                .to_owned()
        };
        let mut graph = LandmarkGraph::default();
        let mut index: HashMap<Vec<FactId>, u32> = HashMap::new();
        // Facts that are a fact landmark: no disjunctive landmark may contain them.
        let mut simple = vec![false; facts];
        for &goal in &task.goal {
            graph.add(&mut index, vec![goal], true);
            simple[goal.index()] = true;
        }
        if h1 {
            for fact in relaxed.h1_landmarks(task, &initial) {
                graph.add(&mut index, vec![fact], false);
                simple[fact.index()] = true;
            }
        }
        let mut next = 0;
        // First achievers of the landmarks not true initially, by landmark.
        let mut first_achievers: Vec<Option<Vec<OperatorId>>> = Vec::new();
        while next < graph.landmarks.len() {
            let landmark = next as u32;
            next += 1;
            first_achievers.resize(graph.landmarks.len(), None);
            let members = graph.landmarks[landmark as usize].facts.clone();
            if members.iter().any(|&f| crate::task::holds(&initial, f)) {
                continue;
            }
            let mut excluded = vec![false; facts];
            members.iter().for_each(|f| excluded[f.index()] = true);
            let reached = relaxed.reachable_without(&initial, facts, &excluded);
            let mut first: Vec<u32> = members
                .iter()
                .flat_map(|f| relaxed.achievers.get(f.index()).iter().copied())
                .filter(|&op| {
                    relaxed
                        .precondition
                        .get(op as usize)
                        .iter()
                        .all(|&p| reached[p as usize])
                })
                .collect();
            first.sort_unstable();
            first.dedup();
            let mut operators: Vec<OperatorId> = first
                .iter()
                .filter_map(|&op| relaxed.origin[op as usize])
                .collect();
            operators.dedup();
            first_achievers[landmark as usize] = Some(operators);
            if first.is_empty() {
                continue; // relaxed unreachable: the task is unsolvable
            }
            // Facts every first achiever needs.
            let mut shared: Vec<u32> = relaxed.precondition.get(first[0] as usize).to_vec();
            for &op in &first[1..] {
                let pre = relaxed.precondition.get(op as usize);
                shared.retain(|fact| pre.contains(fact));
            }
            for &fact in &shared {
                if excluded[fact as usize] {
                    continue;
                }
                simple[fact as usize] = true;
                let parent = graph.add(&mut index, vec![FactId(fact)], false);
                graph.order(parent, landmark);
            }
            // Disjunctions by predicate, where every first achiever needs a fact of it.
            let mut groups: HashMap<String, (Vec<FactId>, usize)> = HashMap::new();
            for &op in &first {
                let mut seen: Vec<String> = Vec::new();
                for &fact in relaxed.precondition.get(op as usize) {
                    if shared.contains(&fact) {
                        continue;
                    }
                    let name = predicate(fact);
                    let group = groups.entry(name.clone()).or_default();
                    group.0.push(FactId(fact));
                    if !seen.contains(&name) {
                        seen.push(name);
                        group.1 += 1;
                    }
                }
            }
            let mut groups: Vec<_> = groups.into_values().collect();
            groups.sort();
            for (mut disjunction, covering) in groups {
                disjunction.sort_unstable();
                disjunction.dedup();
                let keep = covering == first.len()
                    && disjunction.len() > 1
                    && disjunction.len() <= MAX_DISJUNCTION
                    && disjunction.iter().all(|&f| {
                        !simple[f.index()]
                            && !excluded[f.index()]
                            && !crate::task::holds(&initial, f)
                    });
                if keep {
                    let parent = graph.add(&mut index, disjunction, false);
                    graph.order(parent, landmark);
                }
            }
        }
        graph.break_cycles();
        graph.add_reasonable_orderings(&Interference::new(task));
        graph.achievers = graph
            .landmarks
            .iter()
            .map(|landmark| {
                let mut ops: Vec<OperatorId> = landmark
                    .facts
                    .iter()
                    .flat_map(|f| relaxed.achievers.get(f.index()).iter())
                    .filter_map(|&op| relaxed.origin[op as usize])
                    .collect();
                ops.sort_unstable();
                ops.dedup();
                ops
            })
            .collect();
        first_achievers.resize(graph.landmarks.len(), None);
        graph.first_achievers = first_achievers
            .into_iter()
            .zip(&graph.achievers)
            .map(|(first, all)| first.unwrap_or_else(|| all.clone()))
            .collect();
        graph
    }

    /// The landmark with `facts`, added if new.
    fn add(
        &mut self,
        index: &mut HashMap<Vec<FactId>, u32>,
        facts: Vec<FactId>,
        goal: bool,
    ) -> u32 {
        if let Some(&id) = index.get(&facts) {
            return id;
        }
        let id = self.landmarks.len() as u32;
        index.insert(facts.clone(), id);
        self.landmarks.push(Landmark { facts, goal });
        self.parents.push(Vec::new());
        self.children.push(Vec::new());
        id
    }

    /// Orders `before` greedy-necessarily before `after`.
    fn order(&mut self, before: u32, after: u32) {
        if before != after && !self.parents[after as usize].contains(&before) {
            self.parents[after as usize].push(before);
            self.children[before as usize].push(after);
        }
    }

    /// Drops the orderings that close a cycle (depth-first back edges).
    fn break_cycles(&mut self) {
        #[derive(Clone, Copy, PartialEq)]
        enum Mark {
            New,
            Open,
            Done,
        }
        let count = self.landmarks.len();
        let mut mark = vec![Mark::New; count];
        let mut back_edges = Vec::new();
        for root in 0..count {
            if mark[root] != Mark::New {
                continue;
            }
            // (node, next child slot)
            let mut stack = vec![(root, 0usize)];
            mark[root] = Mark::Open;
            while let Some(&mut (node, ref mut slot)) = stack.last_mut() {
                if let Some(&child) = self.children[node].get(*slot) {
                    *slot += 1;
                    match mark[child as usize] {
                        Mark::New => {
                            mark[child as usize] = Mark::Open;
                            stack.push((child as usize, 0));
                        }
                        Mark::Open => back_edges.push((node as u32, child)),
                        Mark::Done => {}
                    }
                } else {
                    mark[node] = Mark::Done;
                    stack.pop();
                }
            }
        }
        for (before, after) in back_edges {
            self.children[before as usize].retain(|&c| c != after);
            self.parents[after as usize].retain(|&p| p != before);
        }
    }

    /// Fills [`LandmarkGraph::reasonable`] (see the [module](self)).
    fn add_reasonable_orderings(&mut self, interference: &Interference) {
        let count = self.landmarks.len();
        self.reasonable = vec![Vec::new(); count];
        for node in 0..count {
            let [after] = self.landmarks[node].facts[..] else {
                continue;
            };
            let candidates: Vec<u32> = if self.landmarks[node].goal {
                (0..count as u32).collect()
            } else {
                self.reasonable_candidates(node)
            };
            for other in candidates {
                let [before] = self.landmarks[other as usize].facts[..] else {
                    continue;
                };
                if other as usize != node
                    && !self.parents[node].contains(&other)
                    && interference.interferes(before, after)
                {
                    self.reasonable[node].push(other);
                }
            }
        }
    }

    /// For a landmark ordered greedy-necessarily before some C: C's other parents and all
    /// their ancestors, sorted.
    fn reasonable_candidates(&self, node: usize) -> Vec<u32> {
        let mut seen = vec![false; self.landmarks.len()];
        let mut pending = Vec::new();
        for &child in &self.children[node] {
            for &parent in &self.parents[child as usize] {
                if parent as usize != node && !seen[parent as usize] {
                    seen[parent as usize] = true;
                    pending.push(parent);
                }
            }
        }
        while let Some(landmark) = pending.pop() {
            for &parent in &self.parents[landmark as usize] {
                if !seen[parent as usize] {
                    seen[parent as usize] = true;
                    pending.push(parent);
                }
            }
        }
        (0..self.landmarks.len() as u32)
            .filter(|&l| seen[l as usize])
            .collect()
    }

    /// Whether landmark `id` holds in `state`.
    #[inline]
    pub fn holds(&self, id: usize, state: &[u64]) -> bool {
        self.landmarks[id]
            .facts
            .iter()
            .any(|&f| crate::task::holds(state, f))
    }
}

/// The interference test of reasonable orderings, over the task's mutex groups.
struct Interference<'t> {
    task: &'t Task,
    /// For each fact, the mutex groups it is in.
    groups: Lists,
    /// For each fact, the operators adding it (unconditionally or not).
    achievers: Vec<Vec<u32>>,
    /// Facts an axiom derives: their achievers share no effect.
    derived: Vec<bool>,
}

impl<'t> Interference<'t> {
    fn new(task: &'t Task) -> Self {
        let facts = task.facts.len();
        let rows: Vec<Vec<u32>> = task
            .mutex_groups
            .iter()
            .map(|group| group.iter().map(|f| f.0).collect())
            .collect();
        let groups = Lists::from_rows(rows.iter().map(Vec::as_slice)).inverse(facts);
        let mut achievers = vec![Vec::new(); facts];
        for (index, op) in task.operators.iter().enumerate() {
            let conditional = op.conditional.iter().flat_map(|effect| &effect.add);
            for fact in op.add.iter().chain(conditional) {
                if achievers[fact.index()].last() != Some(&(index as u32)) {
                    achievers[fact.index()].push(index as u32);
                }
            }
        }
        let mut derived = vec![false; facts];
        task.axioms
            .iter()
            .for_each(|axiom| derived[axiom.head.index()] = true);
        Interference {
            task,
            groups,
            achievers,
            derived,
        }
    }

    fn mutex(&self, a: FactId, b: FactId) -> bool {
        let theirs = self.groups.get(b.index());
        a != b
            && self
                .groups
                .get(a.index())
                .iter()
                .any(|group| theirs.contains(group))
    }

    /// Whether achieving `a` is impossible while `b` holds: they are mutex, or every
    /// achiever of `a` adds a fact mutex with `b` or deletes `b`.
    fn interferes(&self, a: FactId, b: FactId) -> bool {
        if self.mutex(a, b) {
            return true;
        }
        let achievers = &self.achievers[a.index()];
        if achievers.is_empty() || self.derived[a.index()] {
            return false;
        }
        let op = |index: &u32| &self.task.operators[*index as usize];
        let shared_delete = achievers.iter().all(|i| op(i).delete.contains(&b));
        shared_delete
            || op(&achievers[0]).add.iter().any(|&e| {
                e != a && self.mutex(e, b) && achievers[1..].iter().all(|i| op(i).add.contains(&e))
            })
    }
}
