/// Per-call ray statistics, accumulated without allocation.
///
/// ```
/// use whitted::trace::TraceStats;
/// let mut a = TraceStats::default();
/// a.camera_rays = 2;
/// let mut b = TraceStats::default();
/// b.camera_rays = 3;
/// b.max_depth = 4;
/// a.merge(&b);
/// assert_eq!((a.camera_rays, a.max_depth), (5, 4));
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraceStats {
    /// Primary rays traced.
    pub camera_rays: u64,
    /// Shadow rays traced (one per light per shaded hit with a light in front of it).
    pub shadow_rays: u64,
    /// Reflection rays traced.
    pub reflection_rays: u64,
    /// Transmission (refraction) rays traced.
    pub transmission_rays: u64,
    /// Deepest ray-tree level reached (camera rays are depth 0).
    pub max_depth: u32,
    /// Branches not traced because their accumulated weight fell below the threshold.
    pub weight_cutoffs: u64,
    /// Branches not traced because they would exceed the depth limit.
    pub depth_cutoffs: u64,
    /// Times a medium could not be pushed because [`MAX_NESTED_MEDIA`](crate::trace::MAX_NESTED_MEDIA) were open.
    pub media_overflows: u64,
}

impl TraceStats {
    /// All rays traced, of every kind.
    ///
    /// ```
    /// # use whitted::trace::TraceStats;
    /// let s = TraceStats { camera_rays: 1, shadow_rays: 2, ..Default::default() };
    /// assert_eq!(s.total_rays(), 3);
    /// ```
    pub const fn total_rays(&self) -> u64 {
        self.camera_rays + self.shadow_rays + self.reflection_rays + self.transmission_rays
    }

    /// Adds `other`'s counts into `self` (max for `max_depth`).
    ///
    /// ```
    /// # use whitted::trace::TraceStats;
    /// let mut s = TraceStats::default();
    /// s.merge(&TraceStats { shadow_rays: 7, ..Default::default() });
    /// assert_eq!(s.shadow_rays, 7);
    /// ```
    pub fn merge(&mut self, other: &TraceStats) {
        self.camera_rays = self.camera_rays.saturating_add(other.camera_rays);
        self.shadow_rays = self.shadow_rays.saturating_add(other.shadow_rays);
        self.reflection_rays = self.reflection_rays.saturating_add(other.reflection_rays);
        self.transmission_rays = self
            .transmission_rays
            .saturating_add(other.transmission_rays);
        self.max_depth = self.max_depth.max(other.max_depth);
        self.weight_cutoffs = self.weight_cutoffs.saturating_add(other.weight_cutoffs);
        self.depth_cutoffs = self.depth_cutoffs.saturating_add(other.depth_cutoffs);
        self.media_overflows = self.media_overflows.saturating_add(other.media_overflows);
    }
}
