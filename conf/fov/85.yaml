alpha_deg: 85.0
