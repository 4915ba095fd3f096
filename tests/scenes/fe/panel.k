*KEYWORD
$ stiffened panel: plate (part 1, 10 mm) and one web (part 2, 8 mm); units mm, t, s
*TITLE
stiffened panel
*INCLUDE
panel_nodes.k
*ELEMENT_SHELL
$#   eid     pid      n1      n2      n3      n4
       1       1       1       2       7       6
       2       1       2       3       8       7
       3       1       3       4       9       8
       4       1       4       5      10       9
       5       1       6       7      12      11
       6       1       7       8      13      12
       7       1       8       9      14      13
       8       1       9      10      15      14
9,2,6,7,17,16
10,2,7,8,18,17
11,2,8,9,19,18
      12       2       9      10      20      20
      13       2       9      20      19      19
*PART
$# title
plate
$#     pid     secid       mid
         1         1         1
*PART
web stiffener
2,2,2
*SECTION_SHELL
$#   secid    elform      shrf       nip
         1         2     0.833         5
      10.0      10.0      10.0      10.0
*SECTION_SHELL_TITLE
web section
2,2,0.833,5
8.0
*MAT_PLASTIC_KINEMATIC
$#     mid        ro         e        pr      sigy      etan      beta
         1  7.850E-9   210000.       0.3      235.        0.        1.
         0
*MAT_024
2,7.8e-9,200000.,0.3,355.,1000.
0.,0.,0,0
*SET_NODE_LIST
$#     sid
         1
         1         6        11
*BOUNDARY_SPC_SET
1,0,1,1,1,1,1,1
*END
