//! Rigid-body dynamics and control in VDC form.
