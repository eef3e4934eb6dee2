# baseline: TwoHeights over the undivided map ("CPP on the entire map")
method: whole_map
