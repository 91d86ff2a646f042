//! The C struct `FlAdaptiveGmsDesign` against the core's one list of the design
//! (`AdaptiveGmsDesign::fields`): the header's field names, order and C types, and the bytes
//! `fl_adaptive_gms_design_paper` writes, field by field, against `AdaptiveGmsDesign::paper()`.
//! A count is a `uint32_t`, a real a `double` (an unbounded one `INFINITY`), a `(low, high)`
//! pair two doubles `<stem>_lo_<unit>` and `<stem>_hi_<unit>` (the core's `<stem>_range_<unit>`
//! or `<stem>_interval_<unit>`), an enumeration a `uint32_t` whose codes the header's comment
//! lists, an array a C array of the core's capacity.
use frictionlab_core::control::{AdaptiveGmsDesign, DesignField, MAX_BLOCKS, MAX_ORDER};
use frictionlab_ffi::{fl_adaptive_gms_design_paper, FlAdaptiveGmsDesign};
use std::path::PathBuf;

/// One C field: type, name, array length (1 for a scalar), and the comment above it.
#[derive(Debug, Clone, PartialEq)]
struct CField {
    ty: String,
    name: String,
    len: usize,
    comment: String,
}

/// The fields of `typedef struct { ... } NAME;` in a header.
fn struct_fields(header: &str, name: &str) -> Vec<CField> {
    let end = header
        .find(&format!("}} {name};"))
        .unwrap_or_else(|| panic!("{name} not in the header"));
    let start = header[..end].rfind("typedef struct {").expect("typedef struct");
    let body = &header[start + "typedef struct {".len()..end];
    let mut out = Vec::new();
    let mut comment = String::new();
    let mut in_comment = false;
    for line in body.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line.starts_with("/*") {
            in_comment = !line.ends_with("*/");
            comment = line.trim_start_matches("/*").trim_end_matches("*/").trim().to_string();
            continue;
        }
        if in_comment {
            if line.ends_with("*/") {
                in_comment = false;
            } else {
                comment.push_str(line);
            }
            continue;
        }
        let decl = line.trim_end_matches(';');
        let (ty, rest) = decl.split_once(' ').expect("a declaration");
        let (name, len) = match rest.split_once('[') {
            Some((n, l)) => (n.to_string(), l.trim_end_matches(']').parse().expect("an array length")),
            None => (rest.to_string(), 1),
        };
        out.push(CField {
            ty: ty.to_string(),
            name,
            len,
            comment: std::mem::take(&mut comment),
        });
    }
    out
}

/// A value as the C struct should hold it: an integer code or a double.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Value {
    U32(u32),
    F64(u64),
}

/// The code of the meaning that contains `name` in a header comment such as "0: whitened, 1: diagonal.".
fn code(comment: &str, name: &str) -> u32 {
    for part in comment.trim_end_matches('.').split(',') {
        let (c, what) = part.split_once(':').expect("code: meaning");
        if what.contains(name) {
            return c.trim().parse().unwrap();
        }
    }
    panic!("{name:?} is not in the comment {comment:?}")
}

/// The C fields and values the core's list says the struct has (the comments of the header's
/// fields of the same name give the enumerations' codes).
fn expected(header: &[CField]) -> Vec<(CField, Vec<Value>)> {
    let comment_of = |n: &str| {
        header
            .iter()
            .find(|f| f.name == n)
            .map(|f| f.comment.clone())
            .unwrap_or_default()
    };
    let f = |ty: &str, name: &str, len: usize| CField {
        ty: ty.to_string(),
        name: name.to_string(),
        len,
        comment: comment_of(name),
    };
    let real = |v: f64| Value::F64(v.to_bits());
    let mut d = AdaptiveGmsDesign::paper();
    let mut out = Vec::new();
    for (name, field) in d.fields() {
        match field {
            DesignField::Count(v) => out.push((f("uint32_t", name, 1), vec![Value::U32(*v as u32)])),
            DesignField::Real(v) => out.push((f("double", name, 1), vec![real(*v)])),
            DesignField::Range(v) => {
                let (stem, unit) = name
                    .split_once("_range_")
                    .or_else(|| name.split_once("_interval_"))
                    .unwrap_or_else(|| {
                        panic!("a pair's name is <stem>_range_<unit> or <stem>_interval_<unit>: {name}")
                    });
                out.push((f("double", &format!("{stem}_lo_{unit}"), 1), vec![real(v.0)]));
                out.push((f("double", &format!("{stem}_hi_{unit}"), 1), vec![real(v.1)]));
            }
            DesignField::Shape(v) => {
                let c = code(&comment_of(name), v.name());
                out.push((f("uint32_t", name, 1), vec![Value::U32(c)]));
            }
            DesignField::Regressor(v) => {
                let c = code(&comment_of(name), v.name());
                out.push((f("uint32_t", name, 1), vec![Value::U32(c)]));
            }
            DesignField::PerBlock(v) => out.push((f("double", name, MAX_BLOCKS), v.iter().map(|&x| real(x)).collect())),
            DesignField::PerOrder(v) => out.push((f("double", name, MAX_ORDER), v.iter().map(|&x| real(x)).collect())),
        }
    }
    out
}

fn header() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("include/frictionlab.h");
    std::fs::read_to_string(path).expect("the committed header")
}

#[test]
fn the_c_design_struct_has_the_cores_fields_in_order() {
    let c = struct_fields(&header(), "FlAdaptiveGmsDesign");
    let want: Vec<CField> = expected(&c).into_iter().map(|(f, _)| f).collect();
    let strip = |v: &[CField]| {
        v.iter()
            .map(|f| (f.ty.clone(), f.name.clone(), f.len))
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&c), strip(&want));
    assert_eq!(std::mem::size_of::<FlAdaptiveGmsDesign>(), layout(&c).1);
}

/// Each field's byte offset under C's layout rules (u32: 4, double: 8), and the struct's size.
fn layout(fields: &[CField]) -> (Vec<usize>, usize) {
    let (mut at, mut offsets, mut align) = (0usize, Vec::new(), 1usize);
    for f in fields {
        let size = match f.ty.as_str() {
            "uint32_t" => 4,
            "double" => 8,
            other => panic!("unexpected C type {other}"),
        };
        align = align.max(size);
        at = at.div_ceil(size) * size;
        offsets.push(at);
        at += size * f.len;
    }
    (offsets, at.div_ceil(align) * align)
}

#[test]
fn the_c_paper_design_holds_the_cores_defaults() {
    let c = struct_fields(&header(), "FlAdaptiveGmsDesign");
    let mut out = std::mem::MaybeUninit::<FlAdaptiveGmsDesign>::zeroed();
    assert_eq!(unsafe { fl_adaptive_gms_design_paper(out.as_mut_ptr()) }, 0);
    let out = unsafe { out.assume_init() };
    let bytes = unsafe {
        std::slice::from_raw_parts(
            (&out as *const FlAdaptiveGmsDesign).cast::<u8>(),
            std::mem::size_of::<FlAdaptiveGmsDesign>(),
        )
    };
    let (offsets, _) = layout(&c);
    for ((field, values), at) in expected(&c).iter().zip(offsets) {
        for (i, want) in values.iter().enumerate() {
            let got = match want {
                Value::U32(_) => Value::U32(u32::from_ne_bytes(bytes[at..at + 4].try_into().unwrap())),
                Value::F64(_) => {
                    let a = at + 8 * i;
                    Value::F64(u64::from_ne_bytes(bytes[a..a + 8].try_into().unwrap()))
                }
            };
            assert_eq!(got, *want, "{}[{i}]", field.name);
        }
    }
}
