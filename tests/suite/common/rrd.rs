//! Reading a rerun recording back (tests only).

use rerun::external::arrow::array::Array as _;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// What a recording holds: per entity, the `sim_time` points [s] and the
/// instance count of each component at its last row.
#[derive(Debug, Default)]
pub struct Contents {
    pub times: BTreeMap<String, BTreeSet<i64>>,
    pub instances: BTreeMap<(String, String), u64>,
    pub messages: usize,
}

/// Decodes a recording message by message; a file cut by a kill decodes up
/// to its last complete message (`complete` says whether it ended cleanly).
pub fn read(path: &Path) -> (Contents, bool) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut c = Contents::default();
    let mut complete = true;
    for msg in DecoderApp::decode_lazy(file) {
        let Ok(msg) = msg else {
            complete = false;
            break;
        };
        c.messages += 1;
        let LogMsg::ArrowMsg(_, arrow) = msg else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        let entity = chunk.entity_path().to_string();
        if let Some(t) = chunk.timelines().get(&"sim_time".into()) {
            c.times
                .entry(entity.clone())
                .or_default()
                .extend(t.times_raw().iter().copied());
        }
        for desc in chunk.component_descriptors() {
            if let Some(list) = chunk.components().get_array(desc.component)
                && !list.is_empty()
            {
                let n = list.value_length(list.len() - 1) as u64;
                c.instances
                    .insert((entity.clone(), desc.component.to_string()), n);
            }
        }
    }
    (c, complete)
}
