time_base: [20.0
