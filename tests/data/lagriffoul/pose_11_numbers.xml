<!-- A small scene of the benchmark format for the import tests: a fixed Panda, a table, a stick. -->
<problem>
  <objects>
    <obj>
      <name>bs1</name>
      <geom>../../../examples/lagriffoul/stick_blue.obj</geom>
      <pose>1.0 0.0 0.0 1.0  0.0 1.0 0.0 0.1  0.0 0.0 1.0</pose>
      <moveable>true</moveable>
      <grasps>
        <gc type="side">
          <template>1.0 0.0 0.0 0.0  0.0 1.0 0.0 0.0  0.0 0.0 1.0 0.12</template>
          <axis>0.0 0.0 1.0</axis>
        </gc>
      </grasps>
      <sop>
        <template>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0</template>
        <axis>0.0 0.0 1.0</axis>
        <distance>0.0</distance>
      </sop>
    </obj>
    <obj>
      <name>table1</name>
      <geom>../../../examples/lagriffoul/table.obj</geom>
      <pose>1.0 0.0 0.0 1.3  0.0 1.0 0.0 0.0  0.0 0.0 1.0 0.0</pose>
      <moveable>false</moveable>
      <sssp>
        <xmin>-0.75</xmin><xmax>0.65</xmax>
        <ymin>-0.35</ymin><ymax>0.35</ymax>
        <zmin>0.767</zmin><zmax>0.767</zmax>
      </sssp>
      <attachments>
        <name>bs1</name>
      </attachments>
    </obj>
  </objects>
  <robots>
    <robot>
      <name>pr2</name>
      <urdf>models/pr2.urdf</urdf>
      <basepose>1.0 0.0 0.0 0.0  0.0 1.0 0.0 0.0  0.0 0.0 1.0 0.0</basepose>
      <movebase>false</movebase>
    </robot>
  </robots>
  <workspace_bounds>
    <x><low>-1.0</low><high>2.5</high></x>
    <y><low>-1.5</low><high>1.5</high></y>
    <z><low>0.0</low><high>2.0</high></z>
  </workspace_bounds>
</problem>
