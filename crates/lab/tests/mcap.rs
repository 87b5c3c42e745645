//! The MCAP export read back with the `mcap` crate: the documented channels, schemas and
//! message counts.
#![cfg(feature = "mcap")]

use std::collections::BTreeMap;

use frta_lab::mcap_export::{self, CHANNELS, NS_PER_TICK};
use frta_lab::trace::{Record, Tracer};
use frta_sim::{Scenario, SimConfig, simulate};

fn export(instance: u32, cfg: &SimConfig) -> (Vec<Record>, Vec<u8>, mcap_export::Counts) {
    let s = Scenario::paper_instance(instance).expect("shipped");
    let mut tracer = Tracer::new(&s, cfg, "FRTA", 11, 0);
    let report = simulate(&s, &frta_alloc::Frta::new(), cfg, 11, 0, &mut tracer).expect("runs");
    let records = tracer.finish(&report);
    let mut file = std::io::Cursor::new(Vec::new());
    let counts = mcap_export::write(&records, &mut file).expect("writes");
    (records, file.into_inner(), counts)
}

#[test]
fn channels_schemas_and_counts_are_as_documented() {
    for (instance, cfg) in [
        (1, SimConfig::static_scenario()),
        (4, SimConfig::dynamic_scenario()),
    ] {
        let (records, bytes, counts) = export(instance, &cfg);
        let Some(Record::End(report)) = records.last() else {
            panic!("report last")
        };
        let mut seen: BTreeMap<String, (String, String, String, u64)> = BTreeMap::new();
        let mut last_time = 0;
        for m in mcap::MessageStream::new(&bytes).expect("reads") {
            let m = m.expect("message");
            let schema = m
                .channel
                .schema
                .as_ref()
                .expect("every channel has a schema");
            let e = seen.entry(m.channel.topic.clone()).or_insert_with(|| {
                (
                    schema.name.clone(),
                    schema.encoding.clone(),
                    m.channel.message_encoding.clone(),
                    0,
                )
            });
            e.3 += 1;
            let value: serde_json::Value = serde_json::from_slice(&m.data).expect("JSON message");
            let tick = value["tick"].as_u64().expect("every message has its tick");
            assert_eq!(m.log_time, tick * NS_PER_TICK);
            last_time = last_time.max(m.log_time);
            serde_json::from_slice::<serde_json::Value>(&schema.data).expect("the schema is JSON");
        }
        let topics: Vec<&str> = CHANNELS.iter().map(|c| c.0).collect();
        assert_eq!(seen.keys().map(String::as_str).collect::<Vec<_>>(), {
            let mut t = topics.clone();
            t.sort_unstable();
            t
        });
        for (topic, name, _) in CHANNELS {
            let (n, enc, msg, _) = &seen[topic];
            assert_eq!(
                (n.as_str(), enc.as_str(), msg.as_str()),
                (name, "jsonschema", "json")
            );
        }
        let count = |t: &str| seen[t].3;
        let passes = records
            .iter()
            .filter(|r| matches!(r, Record::Pass { .. }))
            .count() as u64;
        let reissues = records
            .iter()
            .filter(|r| matches!(r, Record::Reissue { .. }))
            .count() as u64;
        let ticks = records
            .iter()
            .filter(|r| matches!(r, Record::Tick { .. }))
            .count() as u64;
        let events = records
            .iter()
            .filter(|r| {
                !matches!(
                    r,
                    Record::Header(_) | Record::End(_) | Record::Move { .. } | Record::Tick { .. }
                )
            })
            .count() as u64;
        assert_eq!(count("/robots"), u64::from(report.ticks) + 1);
        assert_eq!(count("/token"), passes + reissues);
        assert_eq!(count("/figures"), ticks);
        assert_eq!(count("/events"), events);
        assert!(count("/tasks") >= report.tasks as u64 + u64::from(report.completed));
        assert_eq!(
            (
                counts.robots,
                counts.tasks,
                counts.token,
                counts.events,
                counts.figures
            ),
            (
                count("/robots"),
                count("/tasks"),
                count("/token"),
                count("/events"),
                count("/figures")
            )
        );
        assert_eq!(last_time, u64::from(report.ticks) * NS_PER_TICK);
        // Summary statistics agree too.
        let summary = mcap::Summary::read(&bytes)
            .expect("summary")
            .expect("has one");
        let stats = summary.stats.expect("statistics");
        assert_eq!(
            stats.message_count,
            counts.robots + counts.tasks + counts.token + counts.events + counts.figures
        );
        assert_eq!(stats.channel_count, 5);
    }
}
