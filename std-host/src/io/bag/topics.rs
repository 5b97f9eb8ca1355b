//! A bag's topics: listing them with their schemas and counts, checking a topic's schema, and
//! selecting one of its messages by index, time since the start or nearest log time.

use alloc::collections::BTreeMap;
use core::cell::Cell;

use super::{Bag, BagError, BagFile, Selection, POINT_CLOUD2};
use crate::io::mcap_index::{Entry, MessageData};
use crate::io::ros::decode_point_cloud2;

impl Bag {
    /// Every topic with its schema name and message count, and for point clouds the size,
    /// frame and fields of the first message.
    pub fn info(&self) -> Result<Vec<TopicInfo>, BagError> {
        let mut topics: BTreeMap<String, TopicInfo> = BTreeMap::new();
        let n = Cell::new(0usize);
        self.for_each_message(
            |f, m| {
                n.set(n.get() + 1);
                let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
                let t = topics
                    .entry(m.channel.topic.clone())
                    .or_insert_with(|| TopicInfo {
                        topic: m.channel.topic.clone(),
                        schema: schema.to_owned(),
                        message_encoding: m.channel.message_encoding.clone(),
                        count: 0,
                        first: None,
                        first_time_ns: m.log_time,
                        last_time_ns: m.log_time,
                    });
                if t.count == 0 && schema == POINT_CLOUD2 {
                    let data = self.data(f, m, &m.channel.topic, 0);
                    let decoded = data.as_ref().map(|d| decode_point_cloud2(d));
                    t.first = Some(match decoded {
                        Err(e) => format!("first message does not read: {e}"),
                        Ok(Ok(c)) => format!(
                            "{} x {}, point_step {}, frame `{}`, fields {}{}",
                            c.width,
                            c.height,
                            c.point_step,
                            c.header.frame_id,
                            c.field_names(),
                            if c.is_dense { "" } else { ", not dense" }
                        ),
                        Ok(Err(e)) => format!("first message does not decode: {e}"),
                    });
                }
                t.count += 1;
                t.first_time_ns = t.first_time_ns.min(m.log_time);
                t.last_time_ns = t.last_time_ns.max(m.log_time);
                Ok(true)
            },
            || format!("after message {} of the bag", n.get()),
        )?;
        Ok(topics.into_values().collect())
    }

    /// The schema name, schema encoding and message encoding of the topic's first message.
    pub(super) fn schema_of(
        &self,
        topic: &str,
    ) -> Result<Option<(String, String, String)>, BagError> {
        let mut found = None;
        self.for_each_message(
            |_, m| {
                if m.channel.topic == topic {
                    let (name, enc) = m
                        .channel
                        .schema
                        .as_ref()
                        .map_or((String::new(), String::new()), |s| {
                            (s.name.clone(), s.encoding.clone())
                        });
                    found = Some((name, enc, m.channel.message_encoding.clone()));
                    return Ok(false);
                }
                Ok(true)
            },
            || "while looking for the topic".into(),
        )?;
        Ok(found)
    }

    /// Refuses a topic the bag lacks (naming its point cloud topics) or one whose schema is
    /// not `expected` in `ros2msg` / `cdr`.
    pub(super) fn check_topic(&self, topic: &str, expected: &str) -> Result<(), BagError> {
        match self.schema_of(topic)? {
            None => {
                let clouds: Vec<String> = self
                    .info()?
                    .into_iter()
                    .filter(|t| t.schema == POINT_CLOUD2)
                    .map(|t| t.topic)
                    .collect();
                Err(BagError::NoTopic {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    available: if clouds.is_empty() {
                        "none".into()
                    } else {
                        clouds.join(", ")
                    },
                })
            }
            Some((name, enc, msg_enc))
                if name != expected || enc != "ros2msg" || msg_enc != "cdr" =>
            {
                Err(BagError::WrongSchema {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    found: format!(
                        "{name}` (schema encoding `{enc}`, message encoding `{msg_enc}`)"
                    ),
                    expected: format!("`{expected}` in `ros2msg` / `cdr`"),
                })
            }
            Some(_) => Ok(()),
        }
    }

    /// The selected message's bytes on a topic of the expected schema, with its index and
    /// log time (ns).
    pub(super) fn message(
        &self,
        topic: &str,
        expected: &str,
        selection: Selection,
    ) -> Result<(usize, u64, MessageData<'_>), BagError> {
        self.check_topic(topic, expected)?;
        let mut start: Option<u64> = None;
        let index = Cell::new(0usize);
        let mut found = None;
        // With Nearest: (distance, index, file, entry) of the nearest so far.
        let mut nearest: Option<(u64, usize, &BagFile, &Entry)> = None;
        self.for_each_message(
            |f, m| {
                let t0 = *start.get_or_insert(m.log_time);
                if m.channel.topic != topic {
                    return Ok(true);
                }
                let hit = match selection {
                    Selection::Index(n) => index.get() == n,
                    #[allow(clippy::cast_precision_loss)]
                    Selection::Time(s) => (m.log_time.saturating_sub(t0)) as f64 * 1e-9 >= s,
                    Selection::Nearest(at) => {
                        let d = m.log_time.abs_diff(at);
                        if nearest
                            .as_ref()
                            .is_none_or(|b| d < b.0 || (d == b.0 && m.log_time < b.3.log_time))
                        {
                            nearest = Some((d, index.get(), f, m));
                        }
                        false
                    }
                };
                if hit {
                    found = Some((index.get(), f, m));
                    return Ok(false);
                }
                index.set(index.get() + 1);
                Ok(true)
            },
            || format!("topic `{topic}` after message {}", index.get()),
        )?;
        let (i, f, m) = found
            .or(nearest.map(|(_, i, f, m)| (i, f, m)))
            .ok_or_else(|| BagError::NoSuchMessage {
                path: self.path.clone(),
                topic: topic.to_owned(),
                count: index.get(),
                asked: match selection {
                    Selection::Index(n) => {
                        format!("--index {n} asks for message {n} (counting from 0)")
                    }
                    Selection::Time(s) => {
                        format!("none is logged {s} s or later after the bag's first message")
                    }
                    Selection::Nearest(_) => "the topic has no message".to_owned(),
                },
            })?;
        Ok((i, m.log_time, self.data(f, m, topic, i)?))
    }
}

/// One topic of a bag, as `budge bag-info` lists it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TopicInfo {
    /// Topic name.
    pub topic: String,
    /// Schema name (`sensor_msgs/msg/PointCloud2`, ...).
    pub schema: String,
    /// Message encoding (`cdr`).
    pub message_encoding: String,
    /// Messages on the topic.
    pub count: usize,
    /// For point clouds: size, point step, frame and fields of the first message.
    pub first: Option<String>,
    /// First log time, ns.
    pub first_time_ns: u64,
    /// Last log time, ns.
    pub last_time_ns: u64,
}
