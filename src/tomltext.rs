//! Where in a TOML text a key or an error is: every message about a
//! scenario, material or grid file names its line and dotted key.

use crate::quote::Num;

/// Line (1-based) of byte `offset` in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// The dotted key written at byte `offset`: the nearest `[table]` header
/// above it and the bare key before the last `=` ahead of it on its line
/// (inline tables add their key: `left = { rho_kgm3 = ... }` gives
/// `setup.left.rho_kgm3`).
pub fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..offset];
    let is_key = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.';
    // Keys of `k = {` openings and the final `k =` on this line, in order:
    // the key characters that end each piece before an `=`.
    let pieces: Vec<&str> = before.split('=').collect();
    let mut parts: Vec<String> = pieces[..pieces.len() - 1]
        .iter()
        .map(|seg| {
            let seg = seg.trim_end();
            let start = seg
                .char_indices()
                .rev()
                .take_while(|&(_, c)| is_key(c))
                .last()
                .map_or(seg.len(), |(i, _)| i);
            seg[start..].to_string()
        })
        .filter(|k| !k.is_empty())
        .collect();
    if parts.is_empty() {
        // The span is the key itself (unknown field): take the word there.
        let word: String = text[offset..].chars().take_while(|&c| is_key(c)).collect();
        if word.is_empty() {
            return None;
        }
        parts.push(word);
    }
    let header = text[..line_start].lines().rev().find_map(|l| {
        l.trim().strip_prefix('[').map(|h| {
            h.trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        })
    });
    let mut key = header
        .filter(|h| !h.is_empty())
        .map(|h| format!("{h}."))
        .unwrap_or_default();
    key.push_str(&parts.join("."));
    Some(key)
}

/// Line where the dotted `key` is written, if it is.
pub fn locate(text: &str, key: &str) -> Option<usize> {
    let doc = toml_edit::Document::parse(text.to_string()).ok()?;
    let mut item = doc.as_item();
    let mut span = None;
    for part in key.split('.') {
        // Array elements by index (`setup.bodies.0.radius_m`).
        item = match part.parse::<usize>() {
            Ok(i) => item.get(i).or_else(|| item.get(part))?,
            Err(_) => item.get(part)?,
        };
        span = item.span().or(span);
    }
    span.map(|s| line_of(text, s.start))
}

/// A deserialisation error placed in its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// 1-based line.
    pub line: usize,
    /// Dotted key, where one is known (`setup.particles`).
    pub key: Option<String>,
    /// Serde's message and the text it points at.
    pub message: String,
}

impl std::fmt::Display for Placed {
    /// `key `k`: message`, for after a `file:line: ` prefix.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(k) = &self.key {
            write!(f, "key `{k}`: ")?;
        }
        f.write_str(&self.message)
    }
}

/// Reads the text of a tagged table (its `kind` taken out) as the variant
/// `kind` names: `(table key, kind, text)` to the error, `None` when it
/// reads or no variant has that name.
pub type Variant<'a> = &'a dyn Fn(&str, &str, &str) -> Option<toml::de::Error>;

/// Places `e`, an error from deserialising `text`, at its line and key.
///
/// Serde reads an internally tagged table (`kind = "..."`: a `[setup]`, an
/// `eos`) whole before it knows the variant, so an error inside one points
/// at the table, with no key: `particles = 300.0` was reported on the
/// `[setup]` line. Such a table is read once more, without its `kind`, as
/// the variant named (`variant`); that error has its own key and line.
///
/// Where a name (an enum's variant: `sph.kernel`, `run.model`) is given a
/// number or a list, serde says only "wanted string or table"; `reread`
/// reads the text once more with a name no variant has in that place, and
/// its answer lists the names allowed.
pub fn place(text: &str, e: &toml::de::Error, variant: Variant, reread: Reread) -> Placed {
    let Some(span) = e.span() else {
        return Placed {
            line: 1,
            key: None,
            message: serde_message(e),
        };
    };
    let outer = Placed {
        line: line_of(text, span.start),
        key: key_at(text, span.start),
        message: format!(
            "{}{}",
            with_names(e, names_allowed(text, e, reread)),
            near(text, span.clone())
        ),
    };
    let table = table_at(text, span.start).or_else(|| outer.key.clone());
    table
        .and_then(|t| place_in_variant(text, &t, variant))
        .unwrap_or(outer)
}

/// Reads a whole text again (the type `place`'s error came from): its
/// error, `None` when it reads.
pub type Reread<'a> = &'a dyn Fn(&str) -> Option<toml::de::Error>;

/// `expected one of `a`, `b``: the names serde allows where `e` says a name
/// was wanted and something else was given.
fn names_allowed(text: &str, e: &toml::de::Error, reread: Reread) -> Option<String> {
    let m = e.message();
    if !(m.starts_with("wanted string or table") || m.contains("expected variant identifier")) {
        return None;
    }
    let span = e.span()?;
    let probe = format!("{}\"\"{}", text.get(..span.start)?, text.get(span.end..)?);
    let again = reread(&probe)?;
    let m = again.message();
    m.starts_with("unknown variant ``")
        .then(|| m.find("expected ").map(|i| m[i..].trim_end().to_string()))?
}

/// Serde's message, with the names allowed (where found) in place of what
/// it says of them.
fn with_names(e: &toml::de::Error, names: Option<String>) -> String {
    let m = serde_message(e);
    match names {
        Some(n) if m.starts_with("wanted string or table") => format!("wanted a name: {n}"),
        Some(n) => m.replacen("expected variant identifier", &n, 1),
        None => m,
    }
}

/// Serde's message, with a number it quotes in full (``floating point
/// `1000...0.0` `` for 1e308, 309 digits) written short, as [`Num`] does.
fn serde_message(e: &toml::de::Error) -> String {
    const FLOAT: &str = "floating point `";
    let m = e.message().trim_end();
    let Some(start) = m.find(FLOAT).map(|i| i + FLOAT.len()) else {
        return m.to_string();
    };
    let Some(len) = m[start..].find('`') else {
        return m.to_string();
    };
    // Short ones as serde has them: `300.0` says it is not a whole number.
    match m[start..start + len].parse::<f64>() {
        Ok(x) if len > 17 => format!("{}{}{}", &m[..start], Num(x), &m[start + len..]),
        _ => m.to_string(),
    }
}

/// ` (at `...`)`: the first line of what an error points at.
fn near(text: &str, span: std::ops::Range<usize>) -> String {
    text.get(span)
        .map(|s| s.lines().next().unwrap_or("").trim().to_string())
        .filter(|s| !s.is_empty())
        .map(|s| format!(" (at `{s}`)"))
        .unwrap_or_default()
}

/// The table whose `[header]` starts at `offset`.
fn table_at(text: &str, offset: usize) -> Option<String> {
    let rest = text.get(offset..)?.strip_prefix('[')?;
    let name = rest.trim_start_matches('[').split(']').next()?.trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// The error of the tagged table `table` read as its variant, placed in
/// `text`; `None` when `table` is not a tagged table or reads as its variant.
fn place_in_variant(text: &str, table: &str, variant: Variant) -> Option<Placed> {
    let doc: toml_edit::DocumentMut = text.parse().ok()?;
    let mut item = doc.as_item();
    for part in table.split('.') {
        item = match part.parse::<usize>() {
            Ok(i) => item.get(i).or_else(|| item.get(part))?,
            Err(_) => item.get(part)?,
        };
    }
    let mut body = match item {
        toml_edit::Item::Table(t) => t.clone(),
        toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => t.clone().into_table(),
        _ => return None,
    };
    let kind = body.remove("kind")?.as_str()?.to_string();
    body.set_implicit(false);
    let body_text = toml_edit::DocumentMut::from(body).to_string();
    let inner = variant(table, &kind, &body_text)?;
    let reread_body = |t: &str| variant(table, &kind, t);
    let names = names_allowed(&body_text, &inner, &reread_body);
    let inner_span = inner.span();
    let inner_key = inner_span.clone().and_then(|s| key_at(&body_text, s.start));
    let key = inner_key.map(|k| format!("{table}.{k}"));
    let line = key
        .as_deref()
        .and_then(|k| locate(text, k))
        .or_else(|| locate(text, table))?;
    let at = inner_span.map(|s| near(&body_text, s)).unwrap_or_default();
    Some(Placed {
        line,
        key: key.or_else(|| Some(table.to_string())),
        message: format!("{}{at}", with_names(&inner, names)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::Eos;
    use crate::scenario::setup::Setup;

    /// The shipped scenes and materials, as (file, text).
    fn shipped() -> Vec<(String, String)> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files = Vec::new();
        for dir in [
            "scenarios/maindl2015",
            "scenarios/validation",
            "scenarios/hard",
            "assets/materials",
        ] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_some_and(|e| e == "toml") {
                    let text = std::fs::read_to_string(&path).unwrap();
                    files.push((path.display().to_string(), text));
                }
            }
        }
        files
    }

    /// The tagged tables of a file: (dotted key, kind, text without kind).
    fn tagged_tables(text: &str) -> Vec<(String, String, String)> {
        let doc: toml_edit::DocumentMut = text.parse().unwrap();
        let mut found = Vec::new();
        let mut visit = |key: String, item: &toml_edit::Item| {
            let table = match item {
                toml_edit::Item::Table(t) => t.clone(),
                toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => t.clone().into_table(),
                _ => return,
            };
            let mut body = table;
            if let Some(kind) = body
                .remove("kind")
                .and_then(|k| k.as_str().map(String::from))
            {
                body.set_implicit(false);
                found.push((key, kind, toml_edit::DocumentMut::from(body).to_string()));
            }
        };
        for (k, item) in doc.iter() {
            visit(k.to_string(), item);
            if let Some(t) = item.as_table() {
                for (k2, sub) in t.iter() {
                    visit(format!("{k}.{k2}"), sub);
                    if let Some(t2) = sub.as_table_like() {
                        for (k3, subsub) in t2.iter() {
                            visit(format!("{k}.{k2}.{k3}"), subsub);
                        }
                    }
                }
            }
        }
        found
    }

    /// Every tagged table of every shipped file reads as its variant, and
    /// a key none has is refused there: so each `kind` that the shipped
    /// files use (all five set-ups, all three EOS) is one the variant
    /// readers know, with the same fields as the enum.
    #[test]
    fn every_shipped_tagged_table_reads_as_its_variant() {
        let mut kinds = std::collections::BTreeSet::new();
        for (file, text) in shipped() {
            for (key, kind, body) in tagged_tables(&text) {
                let read = |body: &str| {
                    if key == "setup" {
                        Setup::variant_error(&kind, body)
                    } else {
                        assert!(key == "eos" || key.ends_with(".eos"), "{file}: {key}");
                        Eos::variant_error(&kind, body)
                    }
                };
                assert!(
                    read(&body).is_none(),
                    "{file}: {key} ({kind}) does not read: {body}"
                );
                let extra = format!("not_a_key_anywhere = 1\n{body}");
                assert!(
                    read(&extra).is_some(),
                    "{file}: {key} ({kind}): no variant reader"
                );
                kinds.insert(kind);
            }
        }
        let want = [
            "block",
            "collision",
            "ideal_gas",
            "linear_elastic",
            "sedov",
            "shock_tube",
            "spheres",
            "tillotson",
        ];
        assert_eq!(kinds.into_iter().collect::<Vec<_>>(), want);
    }

    /// A tagged table read whole: the error is placed at the key inside it.
    #[test]
    fn an_error_inside_a_tagged_table_is_placed_at_its_key() {
        let text = "name = \"gas\"\n\n[eos]\nkind = \"ideal_gas\"\n# a comment\ngamma = \"x\"\n";
        let e = toml::from_str::<crate::material::Material>(text).unwrap_err();
        let eos = |table: &str, kind: &str, body: &str| {
            (table == "eos").then(|| Eos::variant_error(kind, body))?
        };
        let reread = |t: &str| toml::from_str::<crate::material::Material>(t).err();
        let placed = place(text, &e, &eos, &reread);
        assert_eq!(placed.line, 6);
        assert_eq!(placed.key.as_deref(), Some("eos.gamma"));
        assert!(
            placed.message.starts_with("invalid type: string \"x\""),
            "{placed}"
        );
        // Without the variant reader it is where serde put it: the header.
        let outer = place(text, &e, &|_: &str, _: &str, _: &str| None, &reread);
        assert_eq!((outer.line, outer.key), (3, None));
    }

    /// The dotted key at an offset: header, inline-table keys and the key
    /// itself; text before a key that is not a key character (`é`) ends it.
    #[test]
    fn the_key_at_an_offset_joins_header_and_inline_keys() {
        let text = "[setup]\nleft = { rho_kgm3 = 1.0 }\n[run]\n\u{e9}model = 2\nt_end_s = 3\n";
        let at = |needle: &str| key_at(text, text.find(needle).unwrap());
        assert_eq!(at("1.0").as_deref(), Some("setup.left.rho_kgm3"));
        assert_eq!(at("2\n").as_deref(), Some("run.model"));
        assert_eq!(at("t_end_s").as_deref(), Some("run.t_end_s"));
        assert_eq!(at("3\n").as_deref(), Some("run.t_end_s"));
    }

    /// A real serde quotes in full is written short; one as short as
    /// typed keeps its `.0`, which says it is not a whole number.
    #[test]
    fn a_long_real_in_a_message_is_written_short() {
        #[derive(Debug, serde::Deserialize)]
        struct Count {
            #[allow(dead_code)]
            n: usize,
        }
        let message = |text: &str| {
            let e = toml::from_str::<Count>(text).unwrap_err();
            place(text, &e, &|_: &str, _: &str, _: &str| None, &|_: &str| None).message
        };
        assert!(message("n = 1e20").contains("floating point `1e20`"));
        assert!(message("n = 1e308").contains("floating point `1e308`"));
        assert!(message("n = 300.0").contains("floating point `300.0`"));
        assert!(message("n = 2.5").contains("floating point `2.5`"));
    }

    /// A name given a number or a list is told the names allowed.
    #[test]
    fn a_name_given_something_else_is_told_the_names_allowed() {
        let text = "name = \"g\"\n[eos]\nkind = 3\n";
        let reread = |t: &str| toml::from_str::<crate::material::Material>(t).err();
        let e = reread(text).unwrap();
        let placed = place(text, &e, &|_: &str, _: &str, _: &str| None, &reread);
        assert_eq!(placed.key.as_deref(), Some("eos.kind"));
        assert!(
            placed.message.starts_with(
                "invalid type: integer `3`, expected one of `ideal_gas`, `tillotson`, `linear_elastic`"
            ),
            "{placed}"
        );
    }

    /// The serialised form of an EOS (run.json, resumes) is as it was
    /// before the variants were their own structs.
    #[test]
    fn an_eos_serialises_as_its_kind_and_fields() {
        let gas = Eos::IdealGas(crate::eos::IdealGas { gamma: 1.4 });
        assert_eq!(
            serde_json::to_value(&gas).unwrap(),
            serde_json::json!({ "kind": "ideal_gas", "gamma": 1.4 })
        );
        let back: Eos = serde_json::from_str(
            r#"{"kind":"linear_elastic","rho0_kgm3":1.0,"bulk_modulus_pa":2.0}"#,
        )
        .unwrap();
        assert_eq!(
            back,
            Eos::LinearElastic(crate::eos::LinearElastic {
                rho0_kgm3: 1.0,
                bulk_modulus_pa: 2.0
            })
        );
    }
}
