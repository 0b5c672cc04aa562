closed_loop: [['closedloop3D_A', 'closedloop3D_B']]
type: ['3d']
name_mot: ['a1', 'a2']
