"""Course-side helpers of the lecture notebooks."""
