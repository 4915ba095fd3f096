// Pretwisted strip (MacNeal & Harder 1985, the thin variant): length 12, width 1.1, the
// cross-section turned 90° about the length axis (x) from the root (x = 0) to the tip (x = 12).
// Built-in kernel: the translation+rotation extrusion of the root line is a helicoid (its
// Coons patch between the two straight ends and the two helical edges is exact). Units m.
L = 12;
W = 1.1;
Point(1) = {0, -W / 2, 0};
Point(2) = {0, W / 2, 0};
Line(1) = {1, 2};
s[] = Extrude {{L, 0, 0}, {1, 0, 0}, {0, 0, 0}, Pi / 2} { Line{1}; };
Physical Surface("strip") = {s[1]};
