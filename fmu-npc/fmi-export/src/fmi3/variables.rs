//! A model's variables as FMI 3.0 declares them: each array of the table is
//! one variable with its `<Dimension>`, named without `[i]`, whose value
//! reference is its first element's; each scalar is itself; and `time`, the
//! independent variable FMI 3.0 asks for, takes the next free reference.

use crate::variables::{Kind, Table, Variable};

/// One FMI 3.0 variable: a scalar of the table, or all elements of an array.
#[derive(Clone, Copy, Debug)]
pub struct Declared<'t> {
    /// The name without the element index.
    pub name: &'t str,
    /// The table's variables it covers, in element order.
    pub elements: &'t [Variable],
}

impl Declared<'_> {
    pub fn value_reference(&self) -> u32 {
        self.elements[0].value_reference
    }

    pub fn first(&self) -> &Variable {
        &self.elements[0]
    }

    /// The number of elements of an array, `None` for a scalar.
    pub fn dimension(&self) -> Option<usize> {
        self.first().array_index.map(|_| self.elements.len())
    }
}

/// The FMI 3.0 variables of `table`, in value-reference order (a table
/// numbers its variables 0, 1, ... and an array's elements consecutively).
pub fn declared(table: &Table) -> Vec<Declared<'_>> {
    let variables = table.variables();
    let mut found = Vec::new();
    let mut at = 0;
    while at < variables.len() {
        let v = &variables[at];
        let (name, len) = match v.array_index {
            Some(_) => {
                let base = array_name(&v.name);
                let len = variables[at..]
                    .iter()
                    .take_while(|e| e.array_index.is_some() && array_name(&e.name) == base)
                    .count();
                (base, len)
            }
            None => (v.name.as_str(), 1),
        };
        found.push(Declared {
            name,
            elements: &variables[at..at + len],
        });
        at += len;
    }
    found
}

/// The value reference of `time`: the first that no variable of `table` has.
pub fn time_reference(table: &Table) -> u32 {
    u32::try_from(table.variables().len()).expect("a table has fewer than 2^32 variables")
}

/// The FMI 3.0 type of a kind's variables, as its description and its
/// messages name it.
pub fn type_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Real => "Float64",
        Kind::Integer => "Int32",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
    }
}

/// `name` of an element `name[i]`.
fn array_name(element: &str) -> &str {
    element.rsplit_once('[').map_or(element, |(name, _)| name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{Dependency, TableBuilder};

    #[test]
    fn arrays_become_one_variable_and_scalars_stay_themselves() {
        let mut t = TableBuilder::new();
        let ts = t.sample_period(1.0);
        let a = t.parameters("A", &[1.0, -0.5, 0.25], "coefficient {i}");
        let b = t.parameters("B", &[2.0, 3.0], "coefficient {i}");
        let u = t.inputs("meas.y", 4, 0.0, "measurement {i}");
        let y = t.output::<f64>("y", "output", &[&u]);
        let table = t.build();
        let declared = declared(&table);
        let shape: Vec<(&str, u32, Option<usize>)> = declared
            .iter()
            .map(|d| (d.name, d.value_reference(), d.dimension()))
            .collect();
        assert_eq!(
            shape,
            [
                ("Ts", ts.value_references().start, None),
                ("A", a.value_references().start, Some(3)),
                ("B", b.value_references().start, Some(2)),
                ("meas.y", u.value_references().start, Some(4)),
                ("y", y.value_references().start, None),
            ]
        );
        for d in &declared {
            for (i, e) in d.elements.iter().enumerate() {
                assert_eq!(e.value_reference, d.value_reference() + i as u32);
            }
        }
        assert_eq!(
            time_reference(&table),
            11,
            "Ts, A[0..3], B[0..2], meas.y[0..4], y: 0..=10"
        );
    }
}
