# Joint PD gains of the placeholder stand controller and of the WBC's feedback term (eq. 34).
# HyQ's hydraulic joints are stiff; these are our choice (stable at 1 kHz with the fact sheet's
# inertias), in N·m/rad and N·m·s/rad.
kp_haa: 300.0
kp_hfe: 300.0
kp_kfe: 300.0
kd_haa: 8.0
kd_hfe: 8.0
kd_kfe: 8.0
