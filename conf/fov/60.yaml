alpha_deg: 60.0
