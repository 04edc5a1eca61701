//! Error budget (SPEC.md "Error budget"): et1 and the road width et2(α).
