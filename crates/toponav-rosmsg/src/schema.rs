//! The `ros2msg` schema text of a message type: its `.msg` definition,
//! then each type it uses (recursively, each once, in first-use order)
//! after a line of 80 `=` and `MSG: package/Type`, as rosbag2 writes
//! schemas into MCAP files.

/// One message type's definition and its direct dependencies.
#[derive(Clone, Copy)]
pub struct Schema {
    /// Package, for example `"sensor_msgs"`.
    pub package: &'static str,
    /// Type name, for example `"LaserScan"`.
    pub name: &'static str,
    /// The `.msg` text (see [`crate::RosType::MSG`]).
    pub msg: &'static str,
    /// The schemas of the types its fields use directly.
    pub dependencies: fn() -> Vec<Schema>,
}

impl std::fmt::Debug for Schema {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Schema({})", self.full_name())
    }
}

impl Schema {
    /// `package/msg/Type`: the schema name rosbag2 uses.
    pub fn full_name(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }

    /// `package/Type`: how other definitions refer to it.
    pub fn short_name(&self) -> String {
        format!("{}/{}", self.package, self.name)
    }

    /// The full `ros2msg` schema: this type's `.msg` text and every
    /// type it depends on.
    pub fn definition(&self) -> String {
        let mut out = self.msg.trim_end().to_string();
        out.push('\n');
        let mut seen = vec![self.short_name()];
        let mut todo: Vec<Schema> = (self.dependencies)();
        todo.reverse();
        while let Some(s) = todo.pop() {
            let name = s.short_name();
            if seen.contains(&name) {
                continue;
            }
            out.push_str(&"=".repeat(80));
            out.push_str("\nMSG: ");
            out.push_str(&name);
            out.push('\n');
            out.push_str(s.msg.trim_end());
            out.push('\n');
            seen.push(name);
            let mut deps = (s.dependencies)();
            deps.reverse();
            todo.extend(deps);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    /// Every type a definition names is defined in it, exactly once.
    fn check_closed(def: &str) {
        let blocks: Vec<&str> = def.split(&"=".repeat(80)).collect();
        let defined: Vec<&str> = blocks[1..]
            .iter()
            .map(|b| {
                b.trim_start()
                    .lines()
                    .next()
                    .unwrap()
                    .trim_start_matches("MSG: ")
            })
            .collect();
        for (i, d) in defined.iter().enumerate() {
            assert!(!defined[i + 1..].contains(d), "{d} defined twice");
        }
        for line in def
            .lines()
            .filter(|l| !l.starts_with("MSG: ") && !l.starts_with('='))
        {
            let ty = line.split_whitespace().next().unwrap();
            let ty = ty.split('[').next().unwrap();
            if ty.contains('/') {
                assert!(defined.contains(&ty), "{ty} used but not defined in\n{def}");
            }
        }
    }

    #[test]
    fn definitions_name_every_type_they_use_once() {
        use crate::*;
        for s in [
            sensor_msgs::LaserScan::schema(),
            nav_msgs::Odometry::schema(),
            tf2_msgs::TFMessage::schema(),
            geometry_msgs::Twist::schema(),
            geometry_msgs::PointStamped::schema(),
            sensor_msgs::Image::schema(),
            visualization_msgs::MarkerArray::schema(),
            humble::MarkerArray::schema(),
            rosgraph_msgs::Clock::schema(),
        ] {
            check_closed(&s.definition());
        }
        let d = nav_msgs::Odometry::schema().definition();
        assert!(d.starts_with("std_msgs/Header header\nstring child_frame_id\n"));
        assert_eq!(d.matches("MSG: std_msgs/Header").count(), 1);
        assert_eq!(
            nav_msgs::Odometry::schema().full_name(),
            "nav_msgs/msg/Odometry"
        );
    }

    #[test]
    fn humble_markers_have_no_iron_fields() {
        use crate::*;
        let j = visualization_msgs::MarkerArray::schema().definition();
        let h = humble::MarkerArray::schema().definition();
        assert!(j.contains("MSG: visualization_msgs/MeshFile"));
        for f in [
            "texture_resource",
            "uv_coordinates",
            "mesh_file",
            "CompressedImage",
        ] {
            assert!(!h.contains(f), "{f} in the Humble marker");
        }
    }
}
