//! The tests' one scene writer, `spherecast_testkit::scenes::to_toml`
//! (which prints every failing random case as a scene file), against the
//! host's scene files: it writes exactly the text of
//! `spherecast::scene_file::to_toml`, and `spherecast::scene_file::parse`
//! reads that text back to the same scene, on ordinary and extreme random
//! scenes. The testkit cannot call the host's writer itself (it depends on
//! spherecast-core alone, so that core's own tests can use it).

use proptest::prelude::*;
use spherecast::{HostScene, scene_file};
use spherecast_testkit::scenes::{extreme_case, off_grid_case, ordinary_case, to_toml};

proptest! {
    #[test]
    fn the_testkit_writes_what_the_host_writes_and_reads(
        case in prop_oneof![ordinary_case(), off_grid_case(), extreme_case()]
    ) {
        let host: HostScene = case.scene.map_spheres(<[_]>::to_vec);
        let text = to_toml(&case.scene);
        prop_assert_eq!(&text, &scene_file::to_toml(&host));
        let parsed = scene_file::parse(&text, "case.toml")
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(parsed, host);
    }
}
