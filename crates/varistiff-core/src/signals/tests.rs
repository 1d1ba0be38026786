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

/// The text between each pair of markers of `docs/results.md` is its table
/// ([`markdown_table`], [`robot_markdown_table`]); `VARISTIFF_BLESS=1` rewrites it.
#[test]
fn the_results_doc_lists_the_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results.md");
    let mut doc = std::fs::read_to_string(&path).expect("docs/results.md");
    let mut stale = Vec::new();
    let tables = [
        ("signals", markdown_table()),
        ("robot signals", robot_markdown_table()),
    ];
    for (what, table) in tables {
        let begin = format!(
            "<!-- {what}: begin (generated from crates/varistiff-core/src/signals.rs) -->\n"
        );
        let end = format!("<!-- {what}: end -->\n");
        let a = doc.find(&begin).expect("a begin marker") + begin.len();
        let b = doc[a..].find(&end).expect("an end marker") + a;
        if doc[a..b] != table {
            stale.push(what);
            doc.replace_range(a..b, &table);
        }
    }
    if std::env::var_os("VARISTIFF_BLESS").is_some() && !stale.is_empty() {
        std::fs::write(&path, doc).expect("write docs/results.md");
        return;
    }
    assert!(
        stale.is_empty(),
        "docs/results.md's {stale:?} table differs from the core's: rewrite it with \
         VARISTIFF_BLESS=1 cargo test -p varistiff-core --lib signals::tests::"
    );
}
