# The published numbers of Kumar et al., "A Coordinated Dual-Arm Framework for
# Delicate Snap-Fit Assemblies" (arXiv 2511.18153), typed in from the .tex by
# hand, keyed by the name snapfit's benchmark tables use. Each table records the
# paper's \label, its caption, and one entry per row in the paper's row order.
# Row keys are snapfit names (modality / model registry name / part conf stem);
# `label` is the paper's own row text. Nothing here is computed.

sensor_modalities:
  paper_label: tab:sensor_benchmark
  caption: Performance metrics across different sensor modalities using a 1D-CNN classifier.
  rows:
    joint_velocity: {label: Joint Velocity, accuracy: 0.9211, precision: 0.9233, recall: 0.8447, f1: 0.8822}
    joint_effort: {label: Joint Effort, accuracy: 0.9169, precision: 0.8799, recall: 0.8339, f1: 0.8562}
    load_axial: {label: Load Cell (Axial), accuracy: 0.9297, precision: 0.8935, recall: 0.8435, f1: 0.8677}
    tactile: {label: Tactile Sensor, accuracy: 0.8121, precision: 0.7647, recall: 0.6324, f1: 0.6922}
    load_shear: {label: Load Cell (Shear), accuracy: 0.7943, precision: 0.7079, recall: 0.5447, f1: 0.6156}
    microphone: {label: Contact Microphone, accuracy: 0.8874, precision: 0.8461, recall: 0.6252, f1: 0.7190}
    accelerometer: {label: Accelerometer, accuracy: 0.8529, precision: 0.8143, recall: 0.7989, f1: 0.8065}

methods:
  paper_label: tab:method_comparison
  caption: >-
    Result comparison of snap-fit detection with the SVM and R-RNN based methods
    (offline performance evaluated using an 80-10-10 train-validation-test split).
  rows:
    svm: {label: SVM (Doltsinis et al.), tp: 25, tn: 365, accuracy: 0.9630, recall: 1.0000, precision: 0.6250, f1: 0.7692}
    rrnn: {label: R-RNN (Cui et al.), tp: 987, tn: 16655, accuracy: 0.9969, recall: 0.9811, precision: 0.9648, f1: 0.9729}
    snapnet: {label: SnapNet, tp: 440, tn: 6590, accuracy: 0.9972, recall: 0.9778, precision: 0.9778, f1: 0.9778}

ablation:
  paper_label: tab:ablation
  caption: Ablation on SnapNet components.
  rows:
    snapnet: {label: SnapNet, accuracy: 0.9972, precision: 0.9778, recall: 0.9778, f1: 0.9778}
    snapnet_no_attention: {label: w/o Attention, accuracy: 0.9874, precision: 0.9122, recall: 0.8915, f1: 0.9017}
    snapnet_no_gru: {label: w/o GRU, accuracy: 0.9842, precision: 0.8841, recall: 0.8633, f1: 0.8736}
    snapnet_no_cnn: {label: w/o CNN, accuracy: 0.9823, precision: 0.8714, recall: 0.8427, f1: 0.8568}

# The paper states the streaming gap in words only (Sensor Benchmarking section):
# "the same CNN models performed inconsistently during streaming inference".
# Its offline numbers for the two models are the segmented rows below.
streaming_gap:
  paper_label: null
  caption: >-
    1D-CNN good offline but inconsistent in streaming inference; SnapNet built to
    fix it (stated in words, no streaming numbers published).
  claim: >-
    While these results reflect strong offline performance under fixed-length
    windowing, the same CNN models performed inconsistently during streaming inference.
  rows:
    cnn1d/segmented: {label: 1D-CNN (joint velocity), accuracy: 0.9211, precision: 0.9233, recall: 0.8447, f1: 0.8822}
    snapnet/segmented: {label: SnapNet, accuracy: 0.9972, precision: 0.9778, recall: 0.9778, f1: 0.9778}

# Hardware detection rates: 15 trials per part, SnapNet on joint velocity.
detection_fr3:
  paper_label: tab:results_counts
  caption: SnapNet detection rates on FR3.
  rows:
    marker_cap: {label: Marker Pen cap, detected: 14, trials: 15}
    highlighter_cap: {label: Highlighter cap, detected: 15, trials: 15}
    bottle_lid: {label: Water Bottle Lid, detected: 15, trials: 15}
    usb_c: {label: Type-C USB Cable, detected: 13, trials: 15}
    lens_frame: {label: 3D-printed Lens & Frame, detected: 15, trials: 15}
    estop_button: {label: E-stop, detected: 15, trials: 15}
  overall_recall: 0.967

detection_heal:
  paper_label: tab:robust_heal
  caption: SnapNet detection on Addverb Heal cobot.
  rows:
    marker_cap: {label: Marker Pen Cap, detected: 13, trials: 15}
    highlighter_cap: {label: Highlighter Cap, detected: 14, trials: 15}
    usb_c: {label: Type-C USB Cable, detected: 8, trials: 15}
    lens_frame: {label: 3D-printed Lens & Frame, detected: 12, trials: 15}
    estop_button: {label: E-stop, detected: 15, trials: 15}
  overall_recall: 0.826  # as printed; 62/75 = 82.67%, so the paper truncated rather than rounded

# Figure fig:learning_curves: test F1 vs epoch, mean +- std over five folds,
# 500 epochs; the paper gives only the qualitative shape.
learning_curve:
  paper_label: fig:learning_curves
  caption: Test F1 score versus training epoch for SnapNet (mean +- std across five folds).
  claim: rapid convergence by epoch 30 and stable performance thereafter.
  converges_by_epoch: 30
  epochs: 500
  rows: {}

# The closed loop's tables (snapfit closedloop): keyed by controller name.
insertion_schemes:
  paper_label: tab:assembly_ablation
  caption: Ablation on insertion scheme (lens-frame, 15 trials).
  part: lens_frame
  rows:
    position: {success: 6/15 (40%), F_max_N: 25.1 +- 3.8}
    impedance: {success: 11/15 (73%), F_max_N: 22.4 +- 4.2}
    vic: {success: 15/15 (100%), F_max_N: 16.3 +- 3.1}

ds_tracking:
  paper_label: tab:ds_metrics
  rows:
    ds: {eps_sync_mm: 2.1 +- 0.9, eps_dec_mm: 2.6 +- 1.1}
