//! The objects of a task (domain constants and problem objects) and the types each belongs to.

use crate::ast::{Domain, Name, Problem, Type};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// An object, by index into [`Universe::names`].
pub(crate) type ObjectId = u32;

pub(crate) struct Universe {
    pub names: Vec<String>,
    ids: HashMap<String, ObjectId>,
    /// Each object's types, ancestors and `object` included.
    types: Vec<HashSet<String>>,
}

impl Universe {
    pub fn new(domain: &Domain, problem: &Problem) -> Self {
        let parents = domain.type_parents();
        let mut universe = Universe {
            names: Vec::new(),
            ids: HashMap::default(),
            types: Vec::new(),
        };
        for object in domain.constants.iter().chain(&problem.objects) {
            let name = object.item.as_str();
            let id = *universe.ids.entry(name.to_string()).or_insert_with(|| {
                universe.names.push(name.to_string());
                universe.types.push(HashSet::default());
                (universe.names.len() - 1) as ObjectId
            });
            let mut pending: Vec<&str> = object.ty.names().iter().map(Name::as_str).collect();
            while let Some(ty) = pending.pop() {
                if universe.types[id as usize].insert(ty.to_string()) {
                    pending.extend(parents.get(ty).into_iter().flatten());
                }
            }
            universe.types[id as usize].insert("object".into());
        }
        universe
    }

    pub fn id(&self, name: &str) -> Option<ObjectId> {
        self.ids.get(name).copied()
    }

    /// The objects of `ty` (of any member of an `either`), in id order.
    pub fn objects_of(&self, ty: &Type) -> Vec<ObjectId> {
        (0..self.names.len() as ObjectId)
            .filter(|&id| {
                ty.names()
                    .iter()
                    .any(|name| self.types[id as usize].contains(name.as_str()))
            })
            .collect()
    }
}
