<?xml version="1.0"?>
<!-- fuzz finding (urdf target): a joint cycle a -> b -> a. urdfdom's parseURDF links the two
     links to each other through shared_ptr child lists, then finds no root and returns null:
     the two links (and their joints) are never freed. LeakSanitizer reports it. -->
<robot name="cycle">
  <link name="a"/>
  <link name="b"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>
</robot>
