//! The signal table: one consistent list, and the column table of `docs/results.md`
//! written from it.

use crate::signals::*;

#[test]
fn the_table_is_consistent() {
    let mut seen = std::collections::HashSet::new();
    for (i, (s, info)) in ALL.iter().zip(SIGNALS.iter()).enumerate() {
        assert_eq!(*s as usize, i);
        assert_eq!(s.name(), info.name);
        assert_eq!(SIGNAL_NAMES[i], info.name);
        assert_eq!(signal_by_name(info.name), Some(*s));
        assert!(seen.insert(info.name), "{} twice", info.name);
        assert_eq!(info.c_name.to_str().unwrap(), info.name);
        assert_eq!(info.c_unit.to_str().unwrap(), info.unit);
        assert_eq!(info.c_description.to_str().unwrap(), info.description);
        assert!(!info.unit.is_empty() && !info.description.is_empty());
        // one line each: the doc table and the C strings hold no line break or pipe
        for text in [info.name, info.unit, info.description] {
            assert!(!text.contains(['\n', '|']), "{text:?}");
        }
    }
    assert_eq!(signal_by_name("no such signal"), None);
    // a robot's lists are signals of the joint's table, each once
    for list in [&ROBOT_JOINT[..], &ROBOT_TOTAL[..]] {
        for (k, s) in list.iter().enumerate() {
            assert!(!list[..k].contains(s), "{s:?} twice");
        }
    }
    assert_eq!(ROBOT_JOINT_SIGNALS[0], "theta");
    assert_eq!(ROBOT_TOTAL_SIGNALS, ["E_kin", "E_pot", "E_diss", "W_in"]);
}

/// The text between the markers of `docs/results.md` is [`markdown_table`];
/// `VARISTIFF_BLESS=1` rewrites it.
#[test]
fn the_results_doc_lists_the_table() {
    const BEGIN: &str =
        "<!-- signals: begin (generated from crates/varistiff-core/src/signals.rs) -->\n";
    const END: &str = "<!-- signals: end -->\n";
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results.md");
    let doc = std::fs::read_to_string(&path).expect("docs/results.md");
    let a = doc.find(BEGIN).expect("the begin marker") + BEGIN.len();
    let b = doc[a..].find(END).expect("the end marker") + a;
    let table = markdown_table();
    if std::env::var_os("VARISTIFF_BLESS").is_some() && doc[a..b] != table {
        std::fs::write(&path, format!("{}{table}{}", &doc[..a], &doc[b..])).expect("write");
        return;
    }
    assert!(
        doc[a..b] == table,
        "docs/results.md's signal table differs from the core's: rewrite it with \
         VARISTIFF_BLESS=1 cargo test -p varistiff-core --lib signals_tests::"
    );
}
