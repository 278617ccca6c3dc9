<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="RoadProfile" instantiationToken="{9135b41f-f46a-669d-0823-e1562cad0f00}" description="Road height under the tyre: flat, the 20 mm / 10 rad/s half-sine bump, the bench cam (assumed eccentric) or an ISO 8608 random road" generationTool="vcm-adrc fmi_export 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="RoadProfile" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="RoadProfile" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" hasEventMode="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Messages of calls that return fmi3Error (always sent)"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi3Warning or fmi3Discard"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
    <Category name="logAll" description="All categories above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="road_height" valueReference="1" description="road height xr at the current communication point" causality="output" variability="continuous" unit="m"/>
    <Int32 name="profile" valueReference="2" description="0 flat, 1 half-sine bump, 2 bench cam, 3 ISO 8608 random road" causality="parameter" variability="fixed" min="0" max="3" start="1"/>
    <Float64 name="bump_height" valueReference="3" description="bump amplitude" causality="parameter" variability="fixed" unit="m" start="0.02"/>
    <Float64 name="bump_frequency" valueReference="4" description="bump angular frequency: xr = bump_height*sin(bump_frequency*(t - bump_start)) for half a period" causality="parameter" variability="fixed" unit="rad/s" start="10"/>
    <Float64 name="bump_start" valueReference="5" description="time the bump starts" causality="parameter" variability="fixed" unit="s" start="0.1"/>
    <Float64 name="cam_lift" valueReference="6" description="peak-to-peak lift of the (assumed eccentric) cam: xr = cam_lift/2*(1 - cos(2*pi*cam_speed/60*t))" causality="parameter" variability="fixed" unit="m" start="0.01"/>
    <Float64 name="cam_speed" valueReference="7" description="cam speed [rpm]" causality="parameter" variability="fixed" start="50"/>
    <Int32 name="road_class" valueReference="8" description="ISO 8608 class: 0 = A (very good) ... 7 = H (very poor)" causality="parameter" variability="fixed" min="0" max="7" start="2"/>
    <Float64 name="vehicle_speed" valueReference="9" description="vehicle speed over the random road" causality="parameter" variability="fixed" unit="m/s" start="20"/>
    <Int32 name="seed" valueReference="10" description="seed of the random road&apos;s phases (same seed, same road)" causality="parameter" variability="fixed" min="0" start="1"/>
    <Int32 name="harmonics" valueReference="11" description="number of harmonics summed for the random road" causality="parameter" variability="fixed" min="1" max="100000" start="200"/>
    <Float64 name="time" valueReference="12" description="Simulation time" causality="independent" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="1" dependencies="" dependenciesKind=""/>
  </ModelStructure>
</fmiModelDescription>
