# HybridSLAM configuration: every key with its value (hslam config --dump).
# Use with `hslam map --config FILE`; a file may hold any subset of the keys, the
# others keep their defaults. `--set section.key=value` overrides one key.

# Polar Scan Matching (Diosi & Kleeman 2007): the scan matcher of psm and frontend.
psm:
  # Readings beyond this are not used (metres); also capped by the scan's own max range.
  max_range_m: 30.0
  # Readings closer than this are not used (metres: robot body, dust).
  min_range_m: 0.1
  # Median filter window on the ranges (odd; 1 disables): removes mixed pixels (§3.1).
  median_window: 5
  # A segment breaks where range jump and extrapolation error exceed this (metres).
  segment_break_m: 0.2
  # Lasers finer than this (radians) fit each normal over normal_span_m ...
  dense_increment_rad: 0.006981317007977312
  # ... of the point's segment (metres); coarser ones use the two neighbours.
  normal_span_m: 0.1
  # Orientation search of the first orientation step: +- this (radians).
  search_window_rad: 0.34906585039886556
  # Orientation search of the later steps, around the current estimate (radians).
  fine_search_window_rad: 0.052359877559829834
  # Range residuals above this are not associated (metres) ...
  max_error_m: 1.0
  # ... and above this after reduce_after_iterations iterations (metres).
  final_max_error_m: 0.3
  # The constant C of w = C / (dr^2 + C) in the translation step (m^2, §3.3) ...
  weight_c_m2: 0.48999999999999994
  # ... and its value after reduce_after_iterations iterations (m^2).
  final_weight_c_m2: 0.010000000000000002
  # Iterations after which max_error_m and weight_c_m2 take their final values.
  reduce_after_iterations: 10
  # Iteration limit of the PSM iterations.
  max_iterations: 10
  # Converged: the pose changed less than this (metres) ...
  converged_translation_m: 0.002
  # ... and this (radians) ...
  converged_rotation_rad: 0.001
  # ... for this many consecutive iterations (the refinement's last step too).
  converged_steps: 3
  # Gauss-Newton point-to-line steps after the PSM iterations (0: plain PSM).
  refine_iterations: 8
  # A match needs at least this many associated bearings to be trusted ...
  min_associated: 30
  # ... and this share of the current scan's valid points associated.
  min_associated_fraction: 0.25
  # Range noise floor of the covariance (metres): smaller residuals add no certainty.
  range_sigma_floor_m: 0.01
  # Corridor: the weakest direction has below this share of the strongest's information.
  corridor_information_ratio: 0.05

# Laser odometry: chained PSM against a kept reference scan.
laser_odometry:
  # The reference scan is replaced once the current scan is this far from it (metres) ...
  reference_distance_m: 0.5
  # ... or turned this much from it (radians) ...
  reference_angle_rad: 0.35
  # ... or when fewer than this share of its points associate.
  reference_min_overlap: 0.6
  # Wheel-odometry guess: sigma_xy = sigma_m + sigma_per_metre * distance (metres) ...
  odometry_sigma_m: 0.01
  # ... growth of sigma_xy per metre (the constant-velocity guess counts 3x less certain).
  odometry_sigma_per_metre: 0.1
  # Its heading: sigma = rad + rad_per_metre * distance + rad_per_rad * |turn| (radians).
  odometry_sigma_rad: 0.02
  # ... growth of the heading sigma per metre travelled.
  odometry_sigma_rad_per_metre: 0.1
  # ... growth of the heading sigma per radian turned.
  odometry_sigma_rad_per_rad: 0.1
  # Along a corridor's axis the wheel odometry decides: the match's information there is dropped.
  odometry_along_corridors: true
  # Matches further than this squared Mahalanobis distance from the guess are rejected.
  gate_chi2: 400.0
  # Odometry this far from the constant-velocity extrapolation (metres) is suspect ...
  odometry_glitch_m: 0.25
  # ... while the headings agree within this (radians): the scan is also matched from it.
  odometry_glitch_rad: 0.25
  # That match wins if the odometry-seeded one failed or its e_psm is below this share.
  odometry_overrule_ratio: 0.5
  # An unconverged match farther than this (chi-square) from the guess is kept only ...
  unconverged_gate_chi2: 11.34
  # ... when its capped fit error is below this share of the guess's (an occluder).
  unconverged_fit_ratio: 0.5
  # The glitch check runs only when the previous scan is at most this old (seconds).
  odometry_glitch_max_gap_s: 0.5
  # Speed cap of the constant-velocity extrapolation (m/s).
  max_speed_mps: 2.0
  # Turn-rate cap of the constant-velocity extrapolation (rad/s).
  max_yaw_rate_radps: 3.0
  # Online wheel-odometry calibration against the matches: d' = s d, dtheta' = k dtheta + c d.
  calibration:
    # Fit s, k, c and correct the odometry before it seeds or fills in a match.
    enabled: true
    # Samples are forgotten over about this much path (metres) ...
    forgetting_m: 100.0
    # Identity prior on s and c: worth samples whose squared distances sum to this (m^2) ...
    prior_path_m2: 0.5
    # ... and on k: samples whose squared turns sum to this (rad^2).
    prior_turn_rad2: 0.1
    # |s - 1| and |k - 1| are clamped to this ...
    max_scale_error: 0.2
    # ... and |c| to this (rad/m).
    max_turn_per_metre: 0.5
    # A sample no calibration within the bounds explains to this (metres) is ignored ...
    outlier_m: 0.1
    # ... or to this (radians).
    outlier_rad: 0.1
    # Longer odometry steps between two scans are jumps, passed uncorrected (metres).
    max_increment_m: 1.0

# The FastSLAM particle filter of --method frontend (the first paper).
frontend:
  # The particle set.
  particles:
    # Number of particles N (--particles).
    count: 50
    # Resample when N_eff < resample_threshold * N (0: never, 1: almost always).
    resample_threshold: 0.5
  # odometry|laser|imu-velocity|imu-psm (--motion; the psm method: odometry or laser).
  motion: odometry
  # Particle weights: energy (Eq. 2) or likelihood-field (--measurement).
  measurement: energy
  # weighted (one grid, Eq. 2) or per-particle (one grid each; --map-mode).
  map_mode: weighted
  # Seeds every random draw: same seed, input and options, same output.
  seed: 1
  # The filter updates once the robot moved this far since the last update (metres) ...
  update_distance_m: 0.2
  # ... or turned this much (radians); scans in between follow the motion track ...
  update_angle_rad: 0.1
  # ... and at least this often while the robot stands still (seconds; 0: never).
  update_interval_s: 0.0
  # Refinement prior: sigma_xy = prior_sigma_m + prior_sigma_per_metre * distance ...
  prior_sigma_m: 0.01
  # ... growth of the prior's sigma_xy per metre travelled.
  prior_sigma_per_metre: 0.05
  # Prior heading sigma = rad + rad_per_rad * |turn| + rad_per_metre * distance ...
  prior_sigma_rad: 0.005
  # ... growth of the prior's heading sigma per radian turned.
  prior_sigma_rad_per_rad: 0.05
  # ... growth of the prior's heading sigma per metre travelled.
  prior_sigma_rad_per_metre: 0.02
  # The prior sigmas are multiplied by this for --motion imu-velocity.
  imu_prior_scale: 3.0
  # The refined pose is drawn from N(optimum, sample_scale^2 * information^-1).
  sample_scale: 0.5
  # Odometry motion-model noise around the predicted motion (the proposal).
  proposal:
    # alpha1: rotation noise from rotation (variance per rad^2).
    alpha1: 0.002
    # alpha2: rotation noise from translation (rad^2 per m^2).
    alpha2: 5e-04
    # alpha3: translation noise from translation (per m^2).
    alpha3: 0.002
    # alpha4: translation noise from rotation (m^2 per rad^2).
    alpha4: 1e-04
    # Motions shorter than this (metres) have no direction: the whole turn is rot2.
    min_translation_m: 1e-04
  # The velocity motion model of --motion imu-velocity.
  velocity:
    # alpha1: translational-velocity noise from v.
    alpha1: 0.02
    # alpha2: translational-velocity noise from w.
    alpha2: 0.005
    # alpha3: rotational-velocity noise from v.
    alpha3: 0.005
    # alpha4: rotational-velocity noise from w.
    alpha4: 0.02
    # alpha5: final-rotation (gamma) noise from v.
    alpha5: 0.001
    # alpha6: final-rotation (gamma) noise from w.
    alpha6: 0.001
  # After the weights collapsed the proposal's variances are scaled by this squared.
  recovery_noise_scale: 4.0
  # Eq. 1: how odometry and PSM are combined (odometry motion only).
  fusion:
    # per-direction (information fusion) or scalar (the paper's Eq. 1 blend).
    mode: per-direction
    # K_p of Eq. 1 (metres): w_s = K_p / e_psm + |dtheta_odom| (scalar mode).
    scan_gain_m: 0.01
    # Odometry (per-direction mode): sigma_xy = sigma_m + sigma_per_metre * distance ...
    odometry_sigma_m: 0.01
    # ... growth of sigma_xy per metre travelled.
    odometry_sigma_per_metre: 0.1
    # Heading: sigma = rad + rad_per_metre * distance + rad_per_rad * |turn| (radians).
    odometry_sigma_rad: 0.02
    # ... growth of the heading sigma per metre travelled.
    odometry_sigma_rad_per_metre: 0.1
    # ... growth of the heading sigma per radian turned.
    odometry_sigma_rad_per_rad: 0.1
    # Condition 1: a mean particle weight below this makes the prediction odometry alone.
    low_weight_sum_threshold: 1e-06
  # Eq. 2: w_p = exp(-c E), E = e_psm + K_T e_position + K_R e_rotation; c per metre.
  energy_c: 100.0
  # Eq. 2's K_T (refined pose's distance from prediction).
  energy_k_t: 1.0
  # Eq. 2's K_R (refined pose's rotation from prediction).
  energy_k_r: 0.5
  # The likelihood field of --measurement likelihood-field.
  likelihood:
    # Standard deviation of the hit Gaussian around the nearest obstacle (metres).
    sigma_m: 0.05
    # Weight of the hit term.
    z_hit: 0.9
    # Weight of the uniform random term.
    z_rand: 0.1
    # Range of the uniform random term (metres).
    z_max_m: 10.0
  # log w += likelihood_scale * sum log p(z_i) - c (K_T e_position + K_R e_rotation).
  likelihood_scale: 0.1
  # Refine each sampled pose against the map before weighting it.
  refine: true
  # Scan-to-map refinement: Gauss-Newton on a distance map, prediction as prior.
  matcher:
    # At most this many end points of a scan are used (evenly spread over the hits).
    max_points: 120
    # Hits farther than this from the laser are not used (metres) ...
    max_range_m: 9.0
    # ... nor within this of the scan's max range: those walls outrun the map (metres).
    range_margin_m: 1.0
    # Gauss-Newton iterations at most ...
    max_iterations: 8
    # ... stopping at a step below this (metres) ...
    min_step_m: 5e-04
    # ... and this (radians).
    min_step_rad: 5e-04
    # Point-to-map distances above this get Huber weights (metres).
    huber_m: 0.1
    # Longer steps are scaled down to this (metres): the map is a good model only nearby ...
    max_step_m: 0.1
    # ... and the same for the rotation (radians).
    max_step_rad: 0.1
    # Polar range error = map distance / cos(beam, normal), the cosine floored at this.
    min_incidence_cos: 0.3
    # Points whose polar range error exceeds this are not associated (metres).
    error_cap_m: 0.3
    # Points nearer to the map than this count as inliers (metres).
    inlier_distance_m: 0.15
    # Sigma of one point's distance to the map (metres, tempered): map against prior.
    map_sigma_m: 0.05
  # The distance map the refinement matches against.
  distance_map:
    # Half side of the window (metres): useful laser range plus the largest pose error.
    half_size_m: 10.0
    # Cells known with p >= this are obstacles.
    occupied_probability: 0.65
    # Distances are clipped here (metres): far from walls only the direction matters.
    max_distance_m: 1.0
  # Threads of the per-particle loop (weighted maps); results do not depend on it.
  threads: 2
  # Eq. 2's K_m: the log-odds of one scan's insertion are scaled by K_m * w_p.
  map_gain: 1.0
  # Weighted map: particles within this distance (metres) ...
  insertion_merge_m: 0.02
  # ... and this angle (radians) of each other are inserted once, weights summed.
  insertion_merge_rad: 0.01
  # Weighted map: at most this many poses inserted per update ...
  max_insertions: 3
  # ... those below this share of the weight dropped (the rest renormalised).
  min_insertion_share: 0.1

# The pose-graph back end of --method hybrid and hslam refine.
backend:
  # A keyframe once the best particle moved this far since the last one (metres) ...
  keyframe_distance_m: 0.5
  # ... or turned this much (radians).
  keyframe_angle_rad: 0.3
  # Sequential edge covariance: this * H^-1 of the PSM match of the two keyframes ...
  sequential_covariance_scale: 10.0
  # ... plus this sigma squared (metres) ...
  sequential_floor_sigma_m: 0.01
  # ... and this (radians) on the diagonal.
  sequential_floor_sigma_rad: 0.005
  # When PSM fails: sigma_xy = floor + this * distance (metres per metre) ...
  sequential_sigma_per_m: 0.05
  # ... and sigma_yaw = floor + this * distance (radians per metre).
  sequential_sigma_rad_per_m: 0.02
  # A verified closure is added once another found within this much path agrees ...
  consistency_window_m: 6.0
  # ... both placing the newer keyframe within this (metres) ...
  consistency_m: 0.1
  # ... plus this per metre of path between their keyframes ...
  consistency_per_m: 0.02
  # ... and this (radians) of the same pose.
  consistency_rad: 0.03
  # An unconfirmed closure is still added if it scores at least this ...
  lone_min_score: 0.66
  # ... and fits the chain of sequential edges between its keyframes (chi-square, 3 dof).
  lone_max_chi2: 11.34
  # A new loop edge with a chi-square above this at the estimate optimises at once ...
  optimize_chi2: 9.0
  # ... otherwise the graph is optimised every this many loop edges (and at the end).
  optimize_every_loops: 25
  # Optimisations wait for this share of the graph's keyframes to be added (0: none).
  optimize_spacing: 0.015
  # Iteration limit of the optimisations during the run (0: graph.max_iterations).
  incremental_max_iterations: 10
  # After optimising, loop edges with a chi-square above this are disabled (3 dof).
  reject_chi2: 16.3
  # Sequential edges and in-between scans: the best particle's motion or the laser track.
  sequential_source: track
  # Move the filter into the corrected frame (and rebuild its map) after optimising ...
  feedback: true
  # ... when the newest keyframe moved at least this far (metres) ...
  feedback_min_shift_m: 0.02
  # ... or turned this much.
  feedback_min_shift_rad: 0.01
  # The rebuilt filter map holds the keyframes within this of the newest (metres; 0: all) ...
  feedback_map_radius_m: 40.0
  # ... the newest per cell of this size and heading quadrant (metres; 0: all of them).
  feedback_map_cell_m: 1.0
  # The run's last scan becomes a keyframe and is searched for loops (ends at the start).
  final_keyframe: true
  # At the end, refine each placed scan against the scans just before and after it ...
  scan_alignment: true
  # ... this many on each side.
  scan_alignment_window: 10
  # Sequential edges from matching each keyframe against the submap of those before it.
  local_match: true
  # The local match searches this many standard deviations of the guesses' noise.
  local_window_sigmas: 3.0
  # Between disagreeing sources a match decides when it fits this much better (0..1).
  local_decisive_share: 0.05
  # The noise of each motion source, learned from the verified local matches.
  evidence:
    # Prior noise: metres per sqrt(metre) of motion (a random walk) ...
    prior_sigma_m: 0.05
    # ... and radians per sqrt(metre).
    prior_sigma_rad: 0.02
    # A turn counts as this much path (metres per radian) ...
    turn_metres_per_rad: 1.0
    # ... and every step as at least this much (metres).
    min_metres: 0.1
    # The prior weighs as this many observations ...
    prior_weight: 10.0
    # ... and the learned noise forgets over this many.
    horizon: 100.0
    # One residual counts at most this many times the current variance.
    residual_cap: 16.0
    # A residual beyond this squared Mahalanobis distance (3 dof) is an outlier.
    outlier_chi2: 16.27
    # Between disagreeing sources, one is preferred when its outlier rate is this lower.
    outlier_rate_margin: 0.02
  # The sequential edges' match against the submap of the keyframes before.
  local:
    # The submap holds the keyframes within this much path before the new one (metres) ...
    submap_travel_m: 15.0
    # ... at most this many of them.
    max_submap_keyframes: 30
    # Hits farther than this are not used (metres).
    max_range_m: 30.0
    # Submap cell size (metres).
    resolution_m: 0.05
    # The search covers at least this around the best guess (metres) ...
    min_window_m: 0.15
    # ... and this (radians).
    min_window_rad: 0.03
    # Neighbouring hits closer than this plus walls_gap_beams x range x beam step ...
    walls_gap_m: 0.2
    # ... are joined by a wall in the search grid ...
    walls_gap_beams: 3.0
    # ... if at most this far apart (metres).
    walls_max_gap_m: 1.0
    # Refused: the refined scan fits the submap's walls less well than this (0..1).
    min_fit_share: 0.1
    # Edge covariance: this * H^-1 of the refinement ...
    covariance_scale: 10.0
    # ... plus this sigma squared (metres) ...
    floor_sigma_m: 0.01
    # ... and this (radians) on the diagonal.
    floor_sigma_rad: 0.002
    # The correlative search (its window narrowed to the guesses' spread).
    search:
      # Translations searched: +- this around the estimate in x and y (metres).
      linear_window_m: 1.0
      # Rotations searched: +- this around the estimate's heading (radians).
      angular_window_rad: 0.2
      # Hits farther than this are not used (metres).
      max_range_m: 30.0
      # At most this many points are scored ...
      max_points: 300
      # ... and with fewer the match is refused.
      min_points: 20
      # Levels of the branch-and-bound tree (a root covers 2^(depth-1) cells a side).
      branch_and_bound_depth: 5
      # Matches scoring below this (mean cell probability, 0..1) are rejected.
      min_score: 0.0
    # Point-to-line ICP against the submap's walls, the guess as prior.
    refinement:
      # Hits farther than this are not used (metres).
      max_range_m: 30.0
      # A point's normal: fitted to its scan's hits within this of it (metres) ...
      normal_span_m: 0.15
      # ... neighbours farther apart than this plus walls_gap_beams x range x beam step ...
      walls_gap_m: 0.2
      # ... (at most walls_max_gap_m) ...
      walls_gap_beams: 3.0
      # ... lie on another surface.
      walls_max_gap_m: 100.0
      # A neighbourhood is a line when its minor scatter is at most this share of the major.
      max_line_ratio: 0.1
      # The reference points are hashed in cells of this size.
      hash_cell_m: 0.25
      # Correspondences: the nearest reference point within this (metres) ...
      max_distance_m: 0.5
      # ... shrinking to this over the iterations ...
      min_distance_m: 0.15
      # ... whose normal is within this of the point's (radians).
      max_normal_angle_rad: 0.5
      # Residuals above this get Huber weights (metres).
      huber_m: 0.05
      # Gauss-Newton iterations at most ...
      max_iterations: 30
      # ... stopping below this step (metres) ...
      min_step_m: 1e-04
      # ... and this (radians).
      min_step_rad: 1e-05
      # The residuals' standard deviation is never taken below this (metres).
      min_sigma_m: 0.01
  # Loop closure beyond the loop search's reach: the last metres against the old map.
  drift:
    # Search for closures at any drift the graph allows.
    enabled: true
    # Only where the drift bound to old keyframes exceeds this (metres) ...
    min_reach_m: 2.0
    # ... at most once per this much path (metres).
    every_m: 3.0
    # The chunk searched: the keyframes within this much path before the new one ...
    chunk_travel_m: 20.0
    # ... at most this many ...
    max_chunk_keyframes: 40
    # ... their hits up to this range (metres) ...
    max_range_m: 20.0
    # ... at most this many searched.
    max_points: 400
    # Old keyframes: at least this much graph path beyond it.
    min_gap_m: 20.0
    # The search grid's cell size (metres).
    resolution_m: 0.2
    # The search window's cap (metres).
    max_window_m: 40.0
    # Levels of the search tree.
    branch_and_bound_depth: 7
    # Beyond this heading window only the turns where the wall directions line up ...
    rotation_window_rad: 0.05
    # ... (correlation peaks of at least this share of the strongest) ...
    min_rotation_peak: 0.3
    # ... at most this many, are searched +- the window.
    max_rotations: 8
    # The best pose must score at least this ...
    min_score: 0.25
    # ... and every pose elsewhere at least this less ...
    distinct_score: 0.03
    # ... elsewhere: farther than this (metres) ...
    distinct_m: 1.5
    # ... or turned more than this (radians).
    distinct_rad: 0.15
    # Refused: fewer of the chunk's points than this share near old walls after ICP ...
    min_inlier_fraction: 0.3
    # ... or fewer than this many of its points found an old wall ...
    min_correspondences: 100
    # ... or ICP moved it farther than this from the search's pose (metres).
    max_refinement_shift_m: 0.6
    # A corridor: the position's variance along one direction exceeds the other's 1/this.
    corridor_ratio: 0.05
    # Edge covariance: this * H^-1 of the ICP ...
    covariance_scale: 10.0
    # ... plus this sigma squared (metres) ...
    floor_sigma_m: 0.05
    # ... and this (radians) on the diagonal.
    floor_sigma_rad: 0.01
  # Loop-closure search: candidates near the estimate, verified against submaps.
  loop:
    # Candidates: keyframes the robot left at least this far of path ago (metres) ...
    min_travel_m: 6.0
    # ... within this distance of the new keyframe's estimate (metres) ...
    search_radius_m: 1.5
    # ... growing by this per metre travelled since the last closure ...
    search_radius_per_m: 0.05
    # ... up to this (metres).
    max_search_radius_m: 8.0
    # Every this many keyframes the wide search covers all of max_search_radius_m (0: never).
    wide_search_every: 4
    # While the last closure is less than this much path back (metres) ...
    sparse_search_within_m: 3.0
    # ... only every this-many-th keyframe is searched for closures.
    sparse_search_every: 2
    # At most this many candidates per keyframe, nearest first ...
    max_candidates: 2
    # ... from submaps at least this far apart along the path (metres).
    candidate_spacing_m: 4.0
    # A submap holds the keyframes within this path distance of its centre (metres) ...
    submap_travel_m: 3.0
    # ... at most this many of them.
    max_submap_keyframes: 13
    # Narrow-search submaps are centred on keyframes with ids a multiple of this.
    submap_stride: 4
    # Submap cell size (metres).
    submap_resolution_m: 0.05
    # Submap insertion range (metres).
    submap_max_range_m: 15.0
    # Submaps kept built (least recently used out).
    cached_submaps: 4
    # Refused: the fine refinement moved farther than this from the lattice match (metres).
    max_refinement_shift_m: 0.15
    # Refused: fewer than this share of the refined points lie near the submap's walls.
    min_inlier_fraction: 0.6
    # Loop edge covariance: this * H^-1 of the refinement ...
    refinement_covariance_scale: 10.0
    # ... plus this sigma squared (metres) ...
    floor_sigma_m: 0.03
    # ... and this (radians) on the diagonal.
    floor_sigma_rad: 0.01
    # A closure moving the keyframe farther than this from its estimate (metres) ...
    two_way_min_shift_m: 0.2
    # ... is refused if the candidate's scan matched back lands farther (metres; 0: off) ...
    two_way_tolerance_m: 0.3
    # ... or turned this much.
    two_way_tolerance_rad: 0.05
    # Searches look at most this + drift_per_m x path metres from the estimate ...
    drift_m: 0.5
    # ... path: metres travelled between the two keyframes.
    drift_per_m: 0.05
    # ... and this + drift_rad_per_m x path radians ...
    drift_rad: 0.1
    # ... of it (within each search's own window).
    drift_rad_per_m: 0.01
    # A match at that window's edge scores this much less: the nearest look-alike wins.
    drift_prior_score: 0.1
    # Candidates whose submap holds less than this share of the scan at the estimate: skipped.
    min_overlap: 0.3
    # Poses within this of the best score (0: off) at least ridge_min_m from it ...
    ridge_score: 0.03
    # ... make a match ambiguous (refused), but for one direction: a corridor closure ...
    ridge_min_m: 0.3
    # ... (the test's step, metres).
    ridge_step_m: 0.1
    # Branch-and-bound search while the search radius fits its window.
    narrow_search:
      # Translations searched: +- this around the estimate in x and y (metres).
      linear_window_m: 2.0
      # Rotations searched: +- this around the estimate's heading (radians).
      angular_window_rad: 0.17453292519943295
      # Hits farther than this are not used (metres).
      max_range_m: 10.0
      # At most this many points are scored ...
      max_points: 400
      # ... and with fewer the match is refused.
      min_points: 20
      # Levels of the branch-and-bound tree (a root covers 2^(depth-1) cells a side).
      branch_and_bound_depth: 5
      # Matches scoring below this (mean cell probability, 0..1) are rejected.
      min_score: 0.62
    # Branch-and-bound search beyond: metres of drift, +-30 degrees.
    wide_search:
      # Translations searched: +- this around the estimate in x and y (metres).
      linear_window_m: 8.0
      # Rotations searched: +- this around the estimate's heading (radians).
      angular_window_rad: 0.5235987755982988
      # Hits farther than this are not used (metres).
      max_range_m: 10.0
      # At most this many points are scored ...
      max_points: 400
      # ... and with fewer the match is refused.
      min_points: 20
      # Levels of the branch-and-bound tree (a root covers 2^(depth-1) cells a side).
      branch_and_bound_depth: 7
      # Matches scoring below this (mean cell probability, 0..1) are rejected.
      min_score: 0.66
    # The submaps' correlation grids.
    correlation_grid:
      # Near misses score: max over neighbours of p * exp(-d^2 / 2 sigma^2) (metres; 0 off).
      smoothing_sigma_m: 0.05
      # Wider or taller windows are clipped around their centre (cells).
      max_side_cells: 1024
    # Fine step of a loop match: Gauss-Newton on the submap's distance map.
    refinement:
      # At most this many end points of a scan are used (evenly spread over the hits).
      max_points: 300
      # Hits farther than this from the laser are not used (metres) ...
      max_range_m: 10.0
      # ... nor within this of the scan's max range: those walls outrun the map (metres).
      range_margin_m: 0.0
      # Gauss-Newton iterations at most ...
      max_iterations: 15
      # ... stopping at a step below this (metres) ...
      min_step_m: 1e-04
      # ... and this (radians).
      min_step_rad: 1e-04
      # Point-to-map distances above this get Huber weights (metres).
      huber_m: 0.05
      # Longer steps are scaled down to this (metres): the map is a good model only nearby ...
      max_step_m: 0.05
      # ... and the same for the rotation (radians).
      max_step_rad: 0.05
      # Polar range error = map distance / cos(beam, normal), the cosine floored at this.
      min_incidence_cos: 0.3
      # Points whose polar range error exceeds this are not associated (metres).
      error_cap_m: 0.3
      # Points nearer to the map than this count as inliers (metres).
      inlier_distance_m: 0.15
      # Sigma of one point's distance to the map (metres, tempered): map against prior.
      map_sigma_m: 0.05
    # The distance map of the fine step.
    distance_map:
      # Half side of the window (metres): useful laser range plus the largest pose error.
      half_size_m: 10.0
      # Cells known with p >= this are obstacles.
      occupied_probability: 0.65
      # Distances are clipped here (metres): far from walls only the direction matters.
      max_distance_m: 1.0
  # The Ceres pose graph (SPARSE_NORMAL_CHOLESKY on SuiteSparse).
  graph:
    # Levenberg-Marquardt iterations per optimisation.
    max_iterations: 50
    # Stop when a step lowers the cost by less than this share (Ceres).
    function_tolerance: 1e-07
    # Stop when a step is smaller than this relative to the poses (Ceres).
    parameter_tolerance: 1e-08
    # Stop when the gradient's max-norm falls below this (Ceres).
    gradient_tolerance: 1e-10
    # Levenberg-Marquardt's first trust region (its first damping is about 1 / this).
    initial_trust_region_radius: 1e+06
    # Robust loss on loop edges (sequential edges get none) ...
    loop_loss: cauchy
    # ... and its scale in standard deviations of the whitened residual.
    loop_loss_scale: 3.0
    # Threads of the Jacobian evaluation (1 keeps results bit-identical).
    num_threads: 1
    # A graph's first optimisation from this many nodes up starts from LAGO's linear estimate when it costs less.
    linear_initial_guess_min_nodes: 1000

# The occupancy grid of every method (the frontend's grids too).
grid:
  # Side of one square cell (metres; --resolution).
  resolution_m: 0.05
  # Log-odds added to the end cell of a beam that hit something (logit(0.7)).
  hit_log_odds: 0.85
  # Log-odds added to each cell a beam passed through (logit(0.4)); negative.
  miss_log_odds: -0.4
  # Lower clamp of a cell's log-odds, so the map can change its mind; |limit| < 4.
  min_log_odds: -2.0
  # Upper clamp of a cell's log-odds; |limit| < 4.
  max_log_odds: 3.5
  # Returns beyond this are no-returns; no ray is traced further (metres, <= 8192 cells).
  max_range_m: 30.0
  # A run whose map would span more than this a side (metres) is refused, naming the scan.
  max_extent_m: 5000.0
  # No-return beams mark free the first min(this, range_max, max_range_m) m; 0 disables.
  no_return_clear_m: 5.0
  # Cells within this of the surface a beam hit (across it) get weaker misses; 0 disables.
  miss_margin_m: 0.25
  # ... they get this share of miss_log_odds (in (0, 1]): grazing beams keep walls.
  miss_margin_scale: 0.25

# Monte Carlo localization in a saved map (hslam localize).
localization:
  # Particles while tracking (--particles).
  particles: 200
  # Particles of a global localization, uniform over the free pixels.
  global_particles: 20000
  # The filter updates once odometry moved this far since the last update (metres) ...
  update_distance_m: 0.1
  # ... or turned this much (radians); scans in between advance by odometry.
  update_angle_rad: 0.05
  # Tracking start: Gaussian spread around the given position (metres, 1 sigma) ...
  initial_sigma_xy_m: 0.2
  # ... and heading (radians, 1 sigma).
  initial_sigma_yaw_rad: 0.1
  # Resample when N_eff < resample_threshold * N.
  resample_threshold: 0.5
  # A scan's log-likelihood enters the weights multiplied by at most this ...
  log_likelihood_scale: 1.0
  # ... and by less where needed to keep N_eff >= this share of its value before.
  min_effective_fraction: 0.1
  # Hits are lengthened by this share of the map's pixel size (--hit-extension).
  hit_extension_cells: 0.5
  # Scans with fewer scored beams than this only move the particles.
  min_scored_beams: 10
  # Augmented MCL: rate of the slow average of the per-beam scan log-likelihood ...
  alpha_slow: 0.01
  # ... and of the fast one; random particles replace max(0, 1 - exp(fast - slow)) ...
  alpha_fast: 0.3
  # ... once that share exceeds this (small dips are noise) ...
  min_random_fraction: 0.1
  # ... capped at this.
  max_random_fraction: 0.2
  # Lost: this many updates in a row far below l_slow start a global search (0: never) ...
  lost_updates: 10
  # ... far meaning l_fast more than this below l_slow (per beam).
  lost_log_likelihood_drop: 1.5
  # The converged search takes over once it out-fits the tracked cloud by this in sum ...
  switch_evidence: 5.0
  # ... (per beam, over its updates), is dropped once as far behind or after this many.
  max_trial_updates: 100
  # A search not converged after this many updates ends (another may start).
  max_search_updates: 500
  # Tracking: a heaviest particle this far from the odometry-moved estimate (metres) ...
  jump_radius_m: 1.0
  # ... takes over only if it fits within this of l_slow (per beam); else dropped.
  jump_max_drop: 0.5
  # When every weight collapses, particles are jittered by this (metres, 1 sigma) ...
  collapse_sigma_xy_m: 0.3
  # ... and this (radians, 1 sigma), and the weights restart uniform.
  collapse_sigma_yaw_rad: 0.2
  # Converged: the cloud's 2-sigma position radius is below this (metres) ...
  converged_radius_m: 0.5
  # ... and its 2-sigma circular heading spread below this (radians).
  converged_heading_rad: 0.17453292519943295
  # The estimate: weighted mean of the particles this close to the heaviest (metres).
  estimate_radius_m: 0.5
  # Odometry motion noise, wider than the model's defaults.
  motion:
    # alpha1: rotation noise from rotation (variance per rad^2).
    alpha1: 0.05
    # alpha2: rotation noise from translation (rad^2 per m^2).
    alpha2: 0.05
    # alpha3: translation noise from translation (per m^2).
    alpha3: 0.02
    # alpha4: translation noise from rotation (m^2 per rad^2).
    alpha4: 0.001
    # Motions shorter than this (metres) have no direction: the whole turn is rot2.
    min_translation_m: 1e-04
  # The measurement model while tracking.
  likelihood:
    # Standard deviation of the hit Gaussian around the nearest obstacle (metres).
    sigma_hit_m: 0.05
    # Weight of the hit term (Table 6.3's z_hit).
    z_hit: 0.9
    # Weight of the uniform random term z_random / z_max; > 0 keeps scores finite.
    z_rand: 0.1
    # Obstacle distances are clipped here (metres); endpoints off the field get it.
    max_distance_m: 1.0
    # Grid cells known with p >= this are obstacles (fields built from grids).
    occupied_probability: 0.65
    # Only every beam_stride-th beam (0, k, 2k, ...) is scored.
    beam_stride: 4
    # Hits farther than this are skipped; also z_max of the random term (metres).
    max_range_m: 30.0
  # The measurement model of a global localization until it converges.
  global_likelihood:
    # Standard deviation of the hit Gaussian around the nearest obstacle (metres).
    sigma_hit_m: 0.25
    # Weight of the hit term (Table 6.3's z_hit).
    z_hit: 0.9
    # Weight of the uniform random term z_random / z_max; > 0 keeps scores finite.
    z_rand: 0.1
    # Obstacle distances are clipped here (metres); endpoints off the field get it.
    max_distance_m: 2.0
    # Grid cells known with p >= this are obstacles (fields built from grids).
    occupied_probability: 0.65
    # Only every beam_stride-th beam (0, k, 2k, ...) is scored.
    beam_stride: 4
    # Hits farther than this are skipped; also z_max of the random term (metres).
    max_range_m: 30.0
  # Online wheel-odometry calibration against the tracked estimate: d' = s d, dtheta' = k dtheta + c d.
  calibration:
    # Fit s, k, c and correct the odometry before it seeds or fills in a match.
    enabled: true
    # Samples are forgotten over about this much path (metres) ...
    forgetting_m: 100.0
    # Identity prior on s and c: worth samples whose squared distances sum to this (m^2) ...
    prior_path_m2: 0.5
    # ... and on k: samples whose squared turns sum to this (rad^2).
    prior_turn_rad2: 0.1
    # |s - 1| and |k - 1| are clamped to this ...
    max_scale_error: 0.2
    # ... and |c| to this (rad/m).
    max_turn_per_metre: 0.5
    # A sample no calibration within the bounds explains to this (metres) is ignored ...
    outlier_m: 0.1
    # ... or to this (radians).
    outlier_rad: 0.1
    # Longer odometry steps between two scans are jumps, passed uncorrected (metres).
    max_increment_m: 1.0
  # A calibration sample spans this much odometry travel while converged (metres) ...
  calibration_sample_m: 0.5
  # ... or this much turn (radians).
  calibration_sample_rad: 0.35
  # Global localization: N_eff may fall at most to this share per update ...
  global_min_effective_fraction: 0.5
  # ... and every particle is jittered by this per update (metres) ...
  global_roughening_xy_m: 0.1
  # ... and this (radians).
  global_roughening_yaw_rad: 0.05
  # Seed of the filter's random generator (--seed).
  seed: 1

# The CARMEN log reader.
reader:
  # Fail on the first bad line instead of skipping it with a warning (--strict).
  strict: false
  # How many skipped-line warnings are kept verbatim (and printed).
  max_kept_warnings: 20
  # Odometry moving faster than this (m/s) jumped: taken as no motion, with a warning (0: off).
  max_odometry_speed_mps: 20.0
